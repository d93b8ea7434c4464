// Time-multiplexed patterns (coded/time_code.hpp): Gray codes, identity captures of every kind,
// synthetic captures (a tilted plane: a homography, blur, noise, albedo, crosstalk) against the
// known mapping, OpenCV's GrayCodePattern (images and decoding), and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/structured_light/graycodepattern.hpp>
#include <stdexcept>

#include <slvs/coded/gray_code.hpp>
#include <slvs/coded/pattern.hpp>

#include "coded_builders.hpp"

namespace slvs {
namespace {

using slvs::testing::invalid_argument_of;

PatternOptions projector(int width, int height, CodedAxes axes) {
  PatternOptions o;
  o.width = width;
  o.height = height;
  o.axes = axes;
  return o;
}

// ---- Gray codes ----

TEST(GrayCode, BinaryRoundTripAndOneBitSteps) {
  for (std::uint32_t b = 0; b < 5000; ++b) {
    ASSERT_EQ(gray_to_binary(binary_to_gray(b)), b);
    ASSERT_EQ(std::popcount(binary_to_gray(b) ^ binary_to_gray(b + 1)), 1);
  }
  EXPECT_EQ(bits_for(1), 0);
  EXPECT_EQ(bits_for(160), 8);
  EXPECT_EQ(bits_for(1024), 10);
  EXPECT_EQ(bits_for(1025), 11);
}

TEST(GrayCode, NaryWordsDifferInOneDigitByOne) {
  for (int base : {2, 3, 8, 27}) {
    const int digits = 3;
    const int count = base * base * base;
    std::vector<int> previous = nary_gray_digits(0, base, digits);
    EXPECT_EQ(nary_gray_value(previous, base), 0);
    for (int v = 1; v < count; ++v) {
      const std::vector<int> word = nary_gray_digits(v, base, digits);
      ASSERT_EQ(nary_gray_value(word, base), v) << "base " << base;
      int changed = 0;
      for (int d = 0; d < digits; ++d) {
        ASSERT_TRUE(word[d] >= 0 && word[d] < base);
        if (word[d] != previous[d]) {
          ++changed;
          EXPECT_EQ(std::abs(word[d] - previous[d]), 1);
        }
      }
      ASSERT_EQ(changed, 1) << "base " << base << " value " << v;
      previous = word;
    }
  }
}

// ---- identity capture ----

struct IdentityCase {
  PatternKind kind;
  TimeCodeOptions time;
  double tolerance;  // |decoded - (i + 0.5)| in projector pixels
};

// Decodes generate() itself: every pixel decoded, within the tolerance, for columns and both.
void expect_identity(const IdentityCase& c, int width, int height, CodedAxes axes) {
  PatternOptions o = projector(width, height, axes);
  o.time = c.time;
  const auto pattern = make_pattern(c.kind, o);
  const std::vector<cv::Mat> images = pattern->generate();
  ASSERT_EQ(static_cast<int>(images.size()), pattern->traits().frames);
  const DecodedMap map = pattern->decode(images);
  const bool want_u = pattern->traits().axes != CodedAxes::kRows;
  const bool want_v = pattern->traits().axes != CodedAxes::kColumns;
  double worst_u = 0.0, worst_v = 0.0, lowest_confidence = 1.0;
  int missing = 0;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double u = map.u.at<double>(y, x), v = map.v.at<double>(y, x);
      if ((want_u && std::isnan(u)) || (want_v && std::isnan(v))) {
        ++missing;
        continue;
      }
      if (want_u) worst_u = std::max(worst_u, std::abs(u - (x + 0.5)));
      if (want_v) worst_v = std::max(worst_v, std::abs(v - (y + 0.5)));
      if (!want_v) {
        EXPECT_TRUE(std::isnan(v));
      }
      lowest_confidence = std::min(lowest_confidence, map.confidence.at<double>(y, x));
    }
  }
  const std::string label = std::string(to_string(c.kind)) + " " + std::to_string(width) + "x" +
                            std::to_string(height) + " " + to_string(axes);
  EXPECT_EQ(missing, 0) << label;
  EXPECT_LE(worst_u, c.tolerance) << label;
  EXPECT_LE(worst_v, c.tolerance) << label;
  EXPECT_GT(lowest_confidence, 0.5) << label;
}

std::vector<IdentityCase> identity_cases() {
  std::vector<IdentityCase> cases;
  TimeCodeOptions plain;
  TimeCodeOptions with_inverse;
  with_inverse.inverse = true;
  TimeCodeOptions nary3;
  nary3.levels = 3;
  TimeCodeOptions phase3;
  phase3.phase_steps = 3;
  phase3.period = 12;
  TimeCodeOptions lines;
  lines.period = 8;
  cases.push_back({PatternKind::kBinary, plain, 0.0});
  cases.push_back({PatternKind::kBinary, with_inverse, 0.0});
  cases.push_back({PatternKind::kGray, plain, 0.0});
  cases.push_back({PatternKind::kGray, with_inverse, 0.0});
  cases.push_back({PatternKind::kNaryGray, plain, 0.0});
  cases.push_back({PatternKind::kNaryGray, nary3, 0.0});
  // Phase: 8-bit rounding of the sinusoid moves phi by up to ~0.5 / 127.5 rad, i.e. P / 2 pi
  // times that: 0.01 px for P = 16.
  cases.push_back({PatternKind::kGrayPhaseShift, plain, 0.02});
  cases.push_back({PatternKind::kGrayPhaseShift, phase3, 0.02});
  cases.push_back({PatternKind::kLineShift, plain, 0.0});
  cases.push_back({PatternKind::kLineShift, lines, 0.0});
  cases.push_back({PatternKind::kOpencvGray, plain, 0.0});
  return cases;
}

TEST(TimeCodeIdentity, EveryKindDecodesItsOwnImages) {
  for (const IdentityCase& c : identity_cases())
    for (CodedAxes axes : {CodedAxes::kColumns, CodedAxes::kBoth, CodedAxes::kRows})
      for (cv::Size size : {cv::Size(160, 96), cv::Size(100, 37)})
        expect_identity(c, size.width, size.height, axes);
}

TEST(TimeCodeIdentity, FewerBitsGiveStripeCentres) {
  PatternOptions o = projector(160, 96, CodedAxes::kBoth);
  o.time.bits = 5;  // 160 columns: 8 bits full, stripes of 8; 96 rows: 7 bits, stripes of 4
  for (PatternKind kind : {PatternKind::kBinary, PatternKind::kGray}) {
    const auto p = make_pattern(kind, o);
    EXPECT_EQ(p->traits().frames, 2 + 5 + 5);
    EXPECT_EQ(p->traits().code_width_u, 8.0);
    EXPECT_EQ(p->traits().code_width_v, 4.0);
    const DecodedMap m = p->decode(p->generate());
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 160; ++x) {
        ASSERT_EQ(m.u.at<double>(y, x), (x / 8) * 8 + 4.0);
        ASSERT_EQ(m.v.at<double>(y, x), (y / 4) * 4 + 2.0);
      }
  }
}

// Identity capture with edges: every projector pixel boundary is an edge at a camera pixel
// boundary, given at the pixel to its right (below, for rows) carried to its centre: exact. A
// pixel is decoded when an edge of one axis lies in it and the other axis (if coded) is dense
// there: all but column 0 (columns), all but (0, 0) (both).
TEST(TimeCodeIdentity, EdgesOfTheStripesThemselves) {
  for (PatternKind kind : {PatternKind::kBinary, PatternKind::kGray})
    for (EdgeMethod method : {EdgeMethod::kThreshold, EdgeMethod::kPositiveNegative})
      for (CodedAxes axes : {CodedAxes::kColumns, CodedAxes::kBoth}) {
        PatternOptions o = projector(100, 37, axes);
        o.time.edges = method;
        o.time.inverse = true;
        const auto p = make_pattern(kind, o);
        const DecodedMap m = p->decode(p->generate());
        int missing = 0;
        double worst = 0.0;
        for (int y = 0; y < o.height; ++y)
          for (int x = 0; x < o.width; ++x) {
            const bool expected = axes == CodedAxes::kColumns ? x > 0 : (x > 0 || y > 0);
            const double u = m.u.at<double>(y, x), v = m.v.at<double>(y, x);
            if (!expected) {
              EXPECT_TRUE(std::isnan(u));
              continue;
            }
            if (std::isnan(u) || (axes == CodedAxes::kBoth && std::isnan(v))) {
              ++missing;
              continue;
            }
            worst = std::max(worst, std::abs(u - (x + 0.5)));
            if (axes == CodedAxes::kBoth) worst = std::max(worst, std::abs(v - (y + 0.5)));
          }
        EXPECT_EQ(missing, 0) << to_string(kind) << " " << to_string(method);
        EXPECT_LE(worst, 1e-12) << to_string(kind) << " " << to_string(method);
      }
}

// ---- synthetic captures ----

// A tilted plane: camera point (continuous, pixel centres at c + 0.5) -> projector point.
struct Capture {
  cv::Matx33d camera_to_projector;
  cv::Size camera;
  double blur_sigma = 0.0;                     // camera pixels
  double noise_sigma = 0.0;                    // grey levels
  double ambient = 0.0;                        // grey levels added to every frame
  bool albedo = false;                         // a smooth reflectance map in [0.45, 1]
  cv::Rect black_region;                       // every frame 0 there (no light: must be refused)
  cv::Matx33d crosstalk = cv::Matx33d::eye();  // RGB camera <- projector (colour patterns)
  double gamma = 1.0;                          // projector response (c / 255)^gamma
  int seed = 1;

  cv::Point2d truth(int c, int r) const {
    const cv::Vec3d q = camera_to_projector * cv::Vec3d(c + 0.5, r + 0.5, 1.0);
    return {q[0] / q[2], q[1] / q[2]};
  }
};

Capture tilted_plane(cv::Size camera) {
  Capture c;
  c.camera = camera;
  // About 2.4 camera pixels per projector pixel, with perspective foreshortening.
  c.camera_to_projector = cv::Matx33d(0.40, 0.04, 3.0, -0.03, 0.42, 4.0, 0.0004, 0.0002, 1.0);
  return c;
}

std::vector<cv::Mat> capture(const Capture& c, const std::vector<cv::Mat>& images) {
  // warpPerspective's map in pixel indices: projector index = S^-1 T S (camera index).
  const cv::Matx33d shift(1, 0, 0.5, 0, 1, 0.5, 0, 0, 1);
  const cv::Matx33d map = shift.inv() * c.camera_to_projector * shift;
  cv::Mat albedo(c.camera, CV_32F, cv::Scalar(1.0));
  if (c.albedo)
    for (int r = 0; r < c.camera.height; ++r)
      for (int k = 0; k < c.camera.width; ++k)
        albedo.at<float>(r, k) = 0.725f + 0.275f * std::sin(0.05 * k) * std::cos(0.07 * r);
  cv::RNG rng(c.seed);
  std::vector<cv::Mat> out;
  for (const cv::Mat& image : images) {
    cv::Mat light;
    image.convertTo(light, CV_32F, 1.0 / 255.0);
    cv::pow(light, c.gamma, light);
    cv::Mat warped;
    cv::warpPerspective(light, warped, map, c.camera, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                        cv::BORDER_CONSTANT, cv::Scalar::all(0));
    if (warped.channels() == 3) {
      cv::Matx33d bgr = c.crosstalk;  // RGB -> BGR on both sides
      cv::Matx33d flip(0, 0, 1, 0, 1, 0, 1, 0, 0);
      cv::transform(warped, warped, flip * bgr * flip);
    }
    std::vector<cv::Mat> channels;
    cv::split(warped, channels);
    for (cv::Mat& ch : channels) {
      ch = ch.mul(albedo) * 255.0 + c.ambient;
      if (c.blur_sigma > 0.0) cv::GaussianBlur(ch, ch, cv::Size(0, 0), c.blur_sigma);
      if (c.noise_sigma > 0.0) {
        cv::Mat noise(ch.size(), CV_32F);
        rng.fill(noise, cv::RNG::NORMAL, 0.0, c.noise_sigma);
        ch += noise;
      }
      if (!c.black_region.empty()) ch(c.black_region).setTo(0.0);
    }
    cv::Mat merged, bytes;
    cv::merge(channels, merged);
    merged.convertTo(bytes, CV_8U);  // rounds and saturates
    out.push_back(bytes);
  }
  return out;
}

struct Score {
  double decoded = 0.0;      // decoded / interior pixels (truth inside the projector, 1 px in)
  double correct = 0.0;      // interior pixels decoded within the code width of the truth / decoded
  double rms = 0.0;          // RMS error (projector pixels) of the correct ones, u and v pooled
  int decoded_in_black = 0;  // decoded pixels of the black region or > 2 px outside the projector
};

// Scores a map against the truth. The band from 1 px inside to 2 px outside the projector's
// border (half-lit through blur and interpolation) is left out.
Score score(const Capture& c, const PatternOptions& o, const Pattern& p, const DecodedMap& m) {
  Score s;
  const bool want_u = p.traits().axes != CodedAxes::kRows;
  const bool want_v = p.traits().axes != CodedAxes::kColumns;
  const auto inside = [&](cv::Point2d t, double margin) {
    return t.x >= margin && t.y >= margin && t.x < o.width - margin && t.y < o.height - margin;
  };
  int interior = 0, decoded = 0, correct = 0, terms = 0;
  double sum2 = 0.0;
  for (int r = 0; r < c.camera.height; ++r) {
    for (int k = 0; k < c.camera.width; ++k) {
      const cv::Point2d t = c.truth(k, r);
      const double u = m.u.at<double>(r, k), v = m.v.at<double>(r, k);
      const bool got = (!want_u || !std::isnan(u)) && (!want_v || !std::isnan(v));
      EXPECT_EQ(got, m.confidence.at<double>(r, k) > 0.0);
      if (c.black_region.contains(cv::Point(k, r)) || !inside(t, -2.0)) {
        s.decoded_in_black += got ? 1 : 0;
        continue;
      }
      if (!inside(t, 1.0)) continue;
      ++interior;
      if (!got) continue;
      ++decoded;
      const double eu = want_u ? u - t.x : 0.0, ev = want_v ? v - t.y : 0.0;
      if (std::abs(eu) > p.traits().code_width_u || std::abs(ev) > p.traits().code_width_v)
        continue;
      ++correct;
      if (want_u) {
        sum2 += eu * eu;
        ++terms;
      }
      if (want_v) {
        sum2 += ev * ev;
        ++terms;
      }
    }
  }
  s.decoded = interior ? double(decoded) / interior : 0.0;
  s.correct = decoded ? double(correct) / decoded : 0.0;
  s.rms = terms ? std::sqrt(sum2 / terms) : 0.0;
  return s;
}

struct WarpCase {
  PatternKind kind;
  TimeCodeOptions time;
  double min_decoded, min_correct, max_rms;
};

Capture realistic_capture() {
  Capture c = tilted_plane(cv::Size(320, 240));
  c.blur_sigma = 0.8;
  c.noise_sigma = 2.0;
  c.ambient = 8.0;
  c.albedo = true;
  c.black_region = cv::Rect(250, 20, 40, 60);
  return c;
}

void expect_warp(const WarpCase& w, CodedAxes axes, const Capture& c) {
  PatternOptions o = projector(128, 96, axes);
  o.time = w.time;
  const auto p = make_pattern(w.kind, o);
  const DecodedMap m = p->decode(capture(c, p->generate()));
  const Score s = score(c, o, *p, m);
  const std::string label =
      std::string(to_string(w.kind)) + " " + to_string(axes) + " edges " + to_string(w.time.edges);
  std::printf("%-40s decoded %.4f correct %.5f rms %.4f px\n", label.c_str(), s.decoded, s.correct,
              s.rms);
  EXPECT_GE(s.decoded, w.min_decoded) << label;
  EXPECT_GE(s.correct, w.min_correct) << label;
  EXPECT_LE(s.rms, w.max_rms) << label;
  EXPECT_EQ(s.decoded_in_black, 0) << label;
}

TEST(TimeCodeWarp, DenseCodesOnATiltedPlane) {
  TimeCodeOptions plain, inverse, nary;
  inverse.inverse = true;
  TimeCodeOptions lines;
  lines.period = 8;
  // Dense codes: a decoded coordinate is the stripe centre, error uniform over a pixel (RMS
  // 1 / sqrt(12) = 0.29); the pixels refused are those across a stripe boundary (blur).
  const std::vector<WarpCase> cases = {
      {PatternKind::kBinary, plain, 0.45, 0.99, 0.32},
      {PatternKind::kGray, plain, 0.55, 0.99, 0.32},
      {PatternKind::kGray, inverse, 0.55, 0.99, 0.32},
      {PatternKind::kGrayPhaseShift, plain, 0.97, 0.995, 0.05},
      {PatternKind::kLineShift, lines, 0.97, 0.995, 0.05},
  };
  for (const WarpCase& w : cases)
    for (CodedAxes axes : {CodedAxes::kColumns, CodedAxes::kBoth})
      expect_warp(w, axes, realistic_capture());
}

// The Gray frames captured 1.5 projector pixels off the fine frames (a Gray / phase boundary
// mismatch: different defocus, a projector's latency, ...): the complementary bit keeps every
// period index right (a plain k = floor(k2 / 2) gets the pixels within 1.5 px of a period
// boundary wrong by one period).
TEST(TimeCodeWarp, PeriodIndexSurvivesAGrayPhaseMismatch) {
  for (PatternKind kind : {PatternKind::kGrayPhaseShift, PatternKind::kLineShift}) {
    PatternOptions o = projector(128, 96, CodedAxes::kBoth);
    const auto p = make_pattern(kind, o);
    const Capture c = realistic_capture();
    Capture shifted = c;
    shifted.camera_to_projector =
        cv::Matx33d(1, 0, 1.5, 0, 1, -1.5, 0, 0, 1) * c.camera_to_projector;
    const std::vector<cv::Mat> images = p->generate();
    std::vector<cv::Mat> frames = capture(c, images);
    const std::vector<cv::Mat> gray = capture(shifted, images);
    // Layout: white, black, then per axis bits_for(2 K) Gray frames and the fine frames.
    const int fine = kind == PatternKind::kGrayPhaseShift ? o.time.phase_steps
                                                          : o.time.period / o.time.line_step;
    int first = 2;
    for (int extent : {o.width, o.height}) {
      const int bits = bits_for(2 * ((extent + o.time.period - 1) / o.time.period));
      for (int i = first; i < first + bits; ++i) frames[i] = gray[i];
      first += bits + fine;
    }
    ASSERT_EQ(first, p->traits().frames);
    const Score s = score(c, o, *p, p->decode(frames));
    std::printf("%s, Gray frames 1.5 px off: decoded %.4f correct %.5f rms %.4f px\n",
                to_string(kind), s.decoded, s.correct, s.rms);
    EXPECT_GE(s.decoded, 0.97) << to_string(kind);
    EXPECT_GE(s.correct, 0.995) << to_string(kind);
  }
}

TEST(TimeCodeWarp, TrobinaEdgesAreSubPixel) {
  TimeCodeOptions threshold, positive_negative;
  threshold.edges = EdgeMethod::kThreshold;
  positive_negative.edges = EdgeMethod::kPositiveNegative;
  positive_negative.inverse = true;
  for (PatternKind kind : {PatternKind::kBinary, PatternKind::kGray})
    for (const TimeCodeOptions& t : {threshold, positive_negative}) {
      // Sparse: about one pixel in 2.4 holds an edge (one per projector column boundary). The
      // RMS bound (0.04 projector px, measured 0.010 - 0.020) is well below the 0.12 px of
      // edges placed at pixel boundaries without interpolation.
      expect_warp({kind, t, 0.25, 0.99, 0.04}, CodedAxes::kColumns, realistic_capture());
      // The row code's edges, along camera columns.
      expect_warp({kind, t, 0.25, 0.99, 0.04}, CodedAxes::kRows, realistic_capture());
      PatternOptions o = projector(128, 96, CodedAxes::kColumns);
      o.time = t;
      EXPECT_FALSE(make_pattern(kind, o)->traits().dense);
    }
}

TEST(TimeCodeWarp, NaryGrayWithCrosstalkAlbedoAndGamma) {
  Capture c = realistic_capture();
  c.crosstalk = cv::Matx33d(0.85, 0.12, 0.03, 0.10, 0.80, 0.10, 0.02, 0.15, 0.83);
  c.gamma = 2.2;
  TimeCodeOptions t;
  t.levels = 3;
  for (int i = 0; i < 9; ++i) t.crosstalk[i] = c.crosstalk.val[i];
  t.projector_gamma = {2.2, 2.2, 2.2};
  t.min_contrast = 20.0;
  expect_warp({PatternKind::kNaryGray, t, 0.45, 0.99, 0.32}, CodedAxes::kColumns, c);
  expect_warp({PatternKind::kNaryGray, t, 0.30, 0.99, 0.32}, CodedAxes::kBoth, c);
  // The same frames decoded without the calibration (identity crosstalk, linear response)
  // decode far fewer pixels correctly: the compensation is what makes it work.
  PatternOptions o = projector(128, 96, CodedAxes::kColumns);
  o.time = t;
  const auto calibrated = make_pattern(PatternKind::kNaryGray, o);
  const std::vector<cv::Mat> frames = capture(c, calibrated->generate());
  o.time.crosstalk = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  o.time.projector_gamma = {1, 1, 1};
  const auto naive = make_pattern(PatternKind::kNaryGray, o);
  const Score with = score(c, o, *calibrated, calibrated->decode(frames));
  const Score without = score(c, o, *naive, naive->decode(frames));
  std::printf("nary_gray calibrated: decoded %.3f correct %.4f; uncalibrated: %.3f, %.4f\n",
              with.decoded, with.correct, without.decoded, without.correct);
  EXPECT_LT(without.decoded * without.correct, 0.5 * with.decoded * with.correct);
}

TEST(TimeCodeWarp, ZeroContrastIsRefusedEverywhere) {
  Capture c = tilted_plane(cv::Size(160, 120));
  c.black_region = cv::Rect(0, 0, 160, 120);  // no light at all
  for (PatternKind kind :
       {PatternKind::kBinary, PatternKind::kGray, PatternKind::kNaryGray,
        PatternKind::kGrayPhaseShift, PatternKind::kLineShift, PatternKind::kOpencvGray}) {
    const auto p = make_pattern(kind, projector(128, 96, CodedAxes::kBoth));
    const DecodedMap m = p->decode(capture(c, p->generate()));
    EXPECT_EQ(cv::countNonZero(m.confidence), 0) << to_string(kind);
    EXPECT_EQ(cv::countNonZero(m.u == m.u), 0) << to_string(kind);  // all NaN
  }
}

// ---- opencv_gray ----

TEST(OpencvGray, ImagesAreByteIdenticalToOpenCV) {
  for (cv::Size size :
       {cv::Size(160, 96), cv::Size(100, 37), cv::Size(256, 128), cv::Size(1024, 768)}) {
    cv::structured_light::GrayCodePattern::Params params;
    params.width = size.width;
    params.height = size.height;
    const auto opencv = cv::structured_light::GrayCodePattern::create(params);
    std::vector<cv::Mat> theirs;
    opencv->generate(theirs);
    cv::Mat black, white;
    opencv->getImagesForShadowMasks(black, white);
    theirs.push_back(white);
    theirs.push_back(black);
    const auto ours = make_pattern(PatternKind::kOpencvGray,
                                   projector(size.width, size.height, CodedAxes::kColumns))
                          ->generate();
    ASSERT_EQ(ours.size(), theirs.size()) << size;
    for (std::size_t i = 0; i < ours.size(); ++i) {
      ASSERT_EQ(ours[i].type(), theirs[i].type()) << i;
      ASSERT_EQ(ours[i].size(), theirs[i].size()) << i;
      ASSERT_EQ(cv::norm(ours[i], theirs[i], cv::NORM_INF), 0.0) << size << " image " << i;
    }
  }
}

TEST(OpencvGray, DecodingAgreesWithGetProjPixel) {
  Capture c = realistic_capture();
  c.noise_sigma = 3.0;
  const PatternOptions o = projector(128, 96, CodedAxes::kBoth);
  const auto p = make_pattern(PatternKind::kOpencvGray, o);
  const std::vector<cv::Mat> frames = capture(c, p->generate());
  const DecodedMap m = p->decode(frames);
  cv::structured_light::GrayCodePattern::Params params;
  params.width = o.width;
  params.height = o.height;
  const auto opencv = cv::structured_light::GrayCodePattern::create(params);
  const std::vector<cv::Mat> pattern_images(frames.begin(), frames.end() - 2);
  const cv::Mat& white = frames[frames.size() - 2];
  const cv::Mat& black = frames.back();
  int theirs = 0, agree = 0, ours_only = 0;
  for (int y = 0; y < c.camera.height; ++y) {
    for (int x = 0; x < c.camera.width; ++x) {
      // OpenCV's shadow mask rule (computeShadowMasks is private): |white - black| > 40.
      const bool lit = std::abs(int(white.at<uchar>(y, x)) - int(black.at<uchar>(y, x))) > 40;
      cv::Point q;
      const bool decoded = lit && !opencv->getProjPixel(pattern_images, x, y, q);
      const bool ours = !std::isnan(m.u.at<double>(y, x));
      if (!decoded) {
        ours_only += ours ? 1 : 0;
        continue;
      }
      ++theirs;
      if (ours && m.u.at<double>(y, x) == q.x + 0.5 && m.v.at<double>(y, x) == q.y + 0.5) ++agree;
    }
  }
  const double agreement = double(agree) / theirs;
  std::printf("opencv_gray: OpenCV decodes %d pixels, ours agree on %.5f, ours only %d\n", theirs,
              agreement, ours_only);
  EXPECT_GT(theirs, 20000);
  EXPECT_GE(agreement, 0.99);
  EXPECT_LE(ours_only, theirs / 100);
}

// ---- bad input ----

TEST(TimeCodeBadInput, FramesAndOptions) {
  const auto gray = make_pattern(PatternKind::kGray, projector(160, 96, CodedAxes::kColumns));
  std::vector<cv::Mat> frames = gray->generate();
  frames.pop_back();
  EXPECT_NE(invalid_argument_of([&] { gray->decode(frames); }).find("expected 10 frames, got 9"),
            std::string::npos);
  frames = gray->generate();
  frames[3] = cv::Mat(50, 50, CV_8UC1, cv::Scalar(0));
  EXPECT_NE(invalid_argument_of([&] { gray->decode(frames); }).find("frame 3 is 50x50"),
            std::string::npos);
  const auto nary = make_pattern(PatternKind::kNaryGray, projector(160, 96, CodedAxes::kColumns));
  frames = nary->generate();
  for (cv::Mat& f : frames) cv::cvtColor(f, f, cv::COLOR_BGR2GRAY);
  EXPECT_NE(invalid_argument_of([&] { nary->decode(frames); }).find("needs colour frames"),
            std::string::npos);

  const auto fails = [](PatternKind kind, const std::function<void(TimeCodeOptions&)>& change) {
    PatternOptions o = projector(160, 96, CodedAxes::kColumns);
    change(o.time);
    return invalid_argument_of([&] { make_pattern(kind, o); });
  };
  using K = PatternKind;
  using T = TimeCodeOptions;
  EXPECT_NE(fails(K::kGray, [](T& t) { t.bits = -1; }).find("time.bits"), std::string::npos);
  EXPECT_NE(fails(K::kGray, [](T& t) { t.min_margin = 1.0; }).find("time.min_margin"),
            std::string::npos);
  EXPECT_NE(fails(K::kBinary, [](T& t) { t.min_contrast = -1; }).find("time.min_contrast"),
            std::string::npos);
  EXPECT_NE(fails(K::kGray, [](T& t) { t.edges = EdgeMethod::kPositiveNegative; })
                .find("time.edges: positive_negative needs time.inverse"),
            std::string::npos);
  EXPECT_NE(
      fails(K::kGrayPhaseShift, [](T& t) { t.edges = EdgeMethod::kThreshold; }).find("time.edges"),
      std::string::npos);
  EXPECT_NE(fails(K::kNaryGray, [](T& t) { t.levels = 1; }).find("time.levels"), std::string::npos);
  EXPECT_NE(fails(K::kNaryGray, [](T& t) { t.crosstalk = {1, 2, 3, 2, 4, 6, 0, 0, 1}; })
                .find("time.crosstalk: must be invertible"),
            std::string::npos);
  EXPECT_NE(
      fails(K::kNaryGray, [](T& t) { t.projector_gamma[1] = 0.0; }).find("time.projector_gamma"),
      std::string::npos);
  EXPECT_NE(fails(K::kGrayPhaseShift, [](T& t) { t.period = 7; }).find("time.period"),
            std::string::npos);
  EXPECT_NE(fails(K::kGrayPhaseShift, [](T& t) { t.phase_steps = 2; }).find("time.phase_steps"),
            std::string::npos);
  EXPECT_NE(
      fails(K::kGrayPhaseShift, [](T& t) { t.min_modulation = 0.0; }).find("time.min_modulation"),
      std::string::npos);
  EXPECT_NE(fails(K::kLineShift, [](T& t) { t.line_step = 3; }).find("time.line_step"),
            std::string::npos);
  EXPECT_NE(fails(K::kOpencvGray, [](T& t) { t.opencv_white_threshold = 300; })
                .find("time.opencv_white_threshold"),
            std::string::npos);
  // A genuine case passes.
  EXPECT_EQ(fails(K::kGray, [](T& t) { t.bits = 4; }), "");
}

}  // namespace
}  // namespace slvs
