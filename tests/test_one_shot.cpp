// One-shot and direct patterns of coded/ (coded/one_shot.hpp): the De Bruijn and M-array
// generators, identity captures of every kind, synthetic captures through a homography (blur,
// noise, coloured albedo, crosstalk), refusal on black, and bad input.
#include <gtest/gtest.h>

#include <functional>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>
#include <string>

#include <slvs/coded/debruijn.hpp>
#include <slvs/coded/marray.hpp>
#include <slvs/coded/marray_pattern.hpp>
#include <slvs/coded/pattern.hpp>
#include <slvs/coded/stripe_patterns.hpp>

namespace slvs {
namespace {

// ---- Generators ----

TEST(DeBruijn, EveryWindowExactlyOnce) {
  for (const auto& [k, n] :
       std::vector<std::pair<int, int>>{{2, 1}, {2, 4}, {2, 10}, {3, 3}, {4, 4}, {5, 3}, {3, 6}}) {
    const std::vector<int> s = de_bruijn_sequence(k, n);
    long long length = 1;
    for (int i = 0; i < n; ++i) length *= k;
    ASSERT_EQ(static_cast<long long>(s.size()), length) << "k=" << k << " n=" << n;
    std::vector<int> seen(static_cast<std::size_t>(length), 0);
    for (std::size_t start = 0; start < s.size(); ++start) {
      long long code = 0;
      for (int i = 0; i < n; ++i) {
        const int symbol = s[(start + i) % s.size()];
        ASSERT_GE(symbol, 0);
        ASSERT_LT(symbol, k);
        code = code * k + symbol;
      }
      ++seen[static_cast<std::size_t>(code)];
    }
    for (long long code = 0; code < length; ++code)
      ASSERT_EQ(seen[static_cast<std::size_t>(code)], 1)
          << "k=" << k << " n=" << n << " window " << code;
  }
  EXPECT_EQ(de_bruijn_sequence(2, 3), (std::vector<int>{0, 0, 0, 1, 0, 1, 1, 1}));
  EXPECT_THROW(de_bruijn_sequence(1, 3), std::invalid_argument);
}

// The smallest Hamming distance between two windows of the array (and whether all are unique).
int min_window_distance(const MArray& a) {
  std::vector<std::int64_t> codes;
  for (int r = 0; r + a.window <= a.rows; ++r)
    for (int c = 0; c + a.window <= a.cols; ++c) codes.push_back(marray_window_code(a, r, c));
  int smallest = a.window * a.window;
  for (std::size_t i = 0; i < codes.size(); ++i)
    for (std::size_t j = i + 1; j < codes.size(); ++j)
      smallest = std::min(smallest, marray_code_distance(codes[i], codes[j], a.symbols, a.window));
  return smallest;
}

TEST(MArray, WindowsUniqueAtHammingDistanceTwo) {
  // The default pattern's array (1024 x 768, spacing 16: 48 x 64 spots, 4 colours, 3 x 3).
  const MArray big = marray_of(PatternOptions{});
  EXPECT_EQ(big.rows, 48);
  EXPECT_EQ(big.cols, 64);
  EXPECT_GE(min_window_distance(big), 2);
  for (int v : big.cells) ASSERT_TRUE(v >= 0 && v < 4);
  // A small one with 3 colours, and uniqueness only with 2 x 2 windows.
  EXPECT_GE(min_window_distance(make_marray(16, 32, 3, 3, 2, 7)), 2);
  EXPECT_GE(min_window_distance(make_marray(10, 12, 4, 2, 1, 7)), 1);
  // Deterministic per seed, different across seeds.
  EXPECT_EQ(make_marray(16, 32, 4, 3, 2, 5).cells, make_marray(16, 32, 4, 3, 2, 5).cells);
  EXPECT_NE(make_marray(16, 32, 4, 3, 2, 5).cells, make_marray(16, 32, 4, 3, 2, 6).cells);
  // 2 x 2 windows over 2 symbols: 16 codes cannot fill 5 x 5 windows: refused, naming options.
  try {
    make_marray(6, 6, 2, 2, 1, 1);
    ADD_FAILURE() << "an impossible array was built";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("marray"), std::string::npos) << e.what();
  }
}

// ---- Helpers ----

PatternOptions small_options(int width, int height) {
  PatternOptions o;
  o.width = width;
  o.height = height;
  o.one_shot.stripe_width = 8;
  o.one_shot.marray_spacing = 8;
  return o;
}

struct Score {
  int decoded = 0;       // pixels with confidence > 0
  int wrong = 0;         // |error| > code width on a coded axis (or no truth there)
  double rms = 0;        // RMS error of the others (both axes pooled for marray)
  double max_error = 0;  // largest error of the others
  bool confidence_in_range = true;
  std::vector<double> errors;  // every decoded pixel's error (the larger axis)
  // The q-quantile of the errors.
  double quantile(double q) const {
    if (errors.empty()) return 0.0;
    std::vector<double> sorted = errors;
    std::sort(sorted.begin(), sorted.end());
    return sorted[static_cast<std::size_t>(q * (sorted.size() - 1))];
  }
  double wrong_fraction() const { return decoded > 0 ? double(wrong) / decoded : 0.0; }
};

// Scores a decoded map against the truth (projector coordinates at each camera pixel centre).
Score score(const DecodedMap& map, const cv::Mat& truth_u, const cv::Mat& truth_v,
            const PatternTraits& traits) {
  Score s;
  double sum = 0;
  int terms = 0;
  for (int y = 0; y < map.u.rows; ++y)
    for (int x = 0; x < map.u.cols; ++x) {
      const double c = map.confidence.at<double>(y, x);
      if (!(c >= 0.0 && c <= 1.0)) s.confidence_in_range = false;
      if (c <= 0) {
        if (!std::isnan(map.u.at<double>(y, x))) s.confidence_in_range = false;
        continue;
      }
      ++s.decoded;
      const double eu = std::abs(map.u.at<double>(y, x) - truth_u.at<double>(y, x));
      double ev = 0;
      const bool rows = traits.axes != CodedAxes::kColumns;
      if (rows) ev = std::abs(map.v.at<double>(y, x) - truth_v.at<double>(y, x));
      s.errors.push_back(std::isnan(eu + ev) ? 1e9 : std::max(eu, ev));
      if (!(eu <= traits.code_width_u) || (rows && !(ev <= traits.code_width_v))) {
        ++s.wrong;
        continue;
      }
      sum += eu * eu;
      ++terms;
      s.max_error = std::max(s.max_error, eu);
      if (rows) {
        sum += ev * ev;
        ++terms;
        s.max_error = std::max(s.max_error, ev);
      }
    }
  s.rms = terms > 0 ? std::sqrt(sum / terms) : 0.0;
  return s;
}

// ---- Identity capture ----

// Decodes the generated images themselves: every correspondence right, the expected count.
void expect_identity(PatternKind kind, const PatternOptions& options, int* decoded_out = nullptr) {
  const int width = options.width, height = options.height;
  const auto pattern = make_pattern(kind, options);
  const PatternTraits traits = pattern->traits();
  const std::vector<cv::Mat> images = pattern->generate();
  ASSERT_EQ(static_cast<int>(images.size()), traits.frames);
  for (const cv::Mat& image : images) {
    ASSERT_EQ(image.cols, width);
    ASSERT_EQ(image.rows, height);
    ASSERT_EQ(image.type(), traits.colour ? CV_8UC3 : CV_8UC1);
  }
  const DecodedMap map = pattern->decode(images);
  cv::Mat truth_u(height, width, CV_64F), truth_v(height, width, CV_64F);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      truth_u.at<double>(y, x) = x + 0.5, truth_v.at<double>(y, x) = y + 0.5;
  const Score s = score(map, truth_u, truth_v, traits);
  const std::string what =
      std::string(to_string(kind)) + " " + std::to_string(width) + "x" + std::to_string(height);
  EXPECT_TRUE(s.confidence_in_range) << what;
  EXPECT_EQ(s.wrong, 0) << what;
  // Count and accuracy per kind.
  int expected = 0;
  double tolerance = 1e-9;
  switch (kind) {
    case PatternKind::kDebruijnStripes: {
      const int stripes = static_cast<int>(debruijn_stripe_code(options).colours.size());
      expected = (stripes - 1) * height;  // one per stripe boundary per row
      break;
    }
    case PatternKind::kPagesDebruijn: {
      const int stripes = static_cast<int>(pages_stripe_code(options).colours.size());
      expected = (stripes - 1 + stripes - 2) * height;  // boundaries and inner stripes' peaks
      break;
    }
    case PatternKind::kMarray: {
      const MArray array = marray_of(options);
      expected = (array.rows - 2) * (array.cols - 2);  // every spot with a full 3 x 3 window
      break;
    }
    case PatternKind::kGreyRamp:
      expected = width * height;
      tolerance = width / 510.0 + 1e-9;  // half an 8-bit level
      break;
    case PatternKind::kRainbow:
      expected = width * height;
      tolerance = width / 2040.0 + 1e-9;  // half a level of the 1020 hue levels
      break;
    default:
      FAIL() << what;
  }
  EXPECT_EQ(s.decoded, expected) << what;
  EXPECT_LE(s.max_error, tolerance) << what;
  if (decoded_out) *decoded_out = s.decoded;
}

const std::vector<PatternKind> kOneShotKinds = {PatternKind::kDebruijnStripes, PatternKind::kMarray,
                                                PatternKind::kGreyRamp, PatternKind::kRainbow,
                                                PatternKind::kPagesDebruijn};

TEST(OneShotIdentity, EveryKindDecodesItsOwnPattern) {
  for (PatternKind kind : kOneShotKinds) {
    expect_identity(kind, small_options(256, 128));
    expect_identity(kind, small_options(250, 97));
    // Odd stripe width and spot spacing.
    PatternOptions odd = small_options(250, 97);
    odd.one_shot.stripe_width = 7;
    odd.one_shot.marray_spacing = 9;
    expect_identity(kind, odd);
  }
}

// At the default projector size the stripes carry the whole sequences (126 and 82 stripes) and
// the M-array has 64 x 48 spots.
TEST(OneShotIdentity, DefaultSizeUsesTheWholeCodes) {
  PatternOptions defaults;
  defaults.height = 64;  // rows are independent for stripes; keeps the test fast
  expect_identity(PatternKind::kDebruijnStripes, defaults);
  expect_identity(PatternKind::kPagesDebruijn, defaults);
  expect_identity(PatternKind::kMarray, PatternOptions{});
}

// One spot painted in another colour: the windows holding it are no longer in the code (Hamming
// distance 2), so its 9 windows are refused, and nothing is decoded wrongly.
TEST(OneShotIdentity, MarrayRefusesWindowsWithAMisreadSpot) {
  const PatternOptions options = small_options(256, 128);
  const auto pattern = make_pattern(PatternKind::kMarray, options);
  std::vector<cv::Mat> images = pattern->generate();
  const MArray array = marray_of(options);
  const int r = 5, c = 9;  // an inner spot
  const int other = (array.at(r, c) + 1) % array.symbols;
  const cv::Vec3b colours[4] = {{0, 0, 255}, {0, 255, 0}, {255, 0, 0}, {0, 255, 255}};  // BGR
  cv::circle(images[0], cv::Point(c * 8 + 4, r * 8 + 4), 3, cv::Scalar(colours[other]), -1);
  const DecodedMap map = pattern->decode(images);
  cv::Mat truth_u(128, 256, CV_64F), truth_v(128, 256, CV_64F);
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 256; ++x)
      truth_u.at<double>(y, x) = x + 0.5, truth_v.at<double>(y, x) = y + 0.5;
  const Score s = score(map, truth_u, truth_v, pattern->traits());
  EXPECT_EQ(s.wrong, 0);
  EXPECT_EQ(s.decoded, (array.rows - 2) * (array.cols - 2) - 9);
}

TEST(OneShotIdentity, PagesGivesAboutTwiceTheCorrespondencesOfDebruijnStripes) {
  int zhang = 0, pages = 0;
  expect_identity(PatternKind::kDebruijnStripes, small_options(256, 128), &zhang);
  expect_identity(PatternKind::kPagesDebruijn, small_options(256, 128), &pages);
  ASSERT_GT(zhang, 0);
  EXPECT_GE(static_cast<double>(pages) / zhang, 1.8);  // 61 / 31 features per row
}

TEST(OneShotIdentity, TraitsAndDefaults) {
  const PatternOptions defaults;
  const auto zhang = make_pattern(PatternKind::kDebruijnStripes, defaults);
  EXPECT_EQ(zhang->traits().code_width_u, 8.0);  // 1024 / 126 stripes
  EXPECT_EQ(debruijn_stripe_code(defaults).colours.size(), 126u);
  EXPECT_FALSE(zhang->traits().dense);
  EXPECT_TRUE(zhang->traits().one_shot);
  EXPECT_EQ(pages_stripe_code(defaults).colours.size(), 82u);  // 3^4 + 1 over 4 hues
  EXPECT_EQ(make_pattern(PatternKind::kPagesDebruijn, defaults)->traits().code_width_u, 12.0);
  const PatternTraits marray = make_pattern(PatternKind::kMarray, defaults)->traits();
  EXPECT_EQ(marray.axes, CodedAxes::kBoth);
  EXPECT_EQ(marray.code_width_u, 16.0);
  const PatternTraits ramp = make_pattern(PatternKind::kGreyRamp, defaults)->traits();
  EXPECT_FALSE(ramp.one_shot);
  EXPECT_EQ(ramp.frames, 2);
  EXPECT_TRUE(ramp.dense);
  PatternOptions reference = defaults;
  reference.one_shot.rainbow_white_reference = true;
  EXPECT_TRUE(make_pattern(PatternKind::kRainbow, defaults)->traits().one_shot);
  EXPECT_FALSE(make_pattern(PatternKind::kRainbow, reference)->traits().one_shot);
  EXPECT_EQ(make_pattern(PatternKind::kRainbow, reference)->traits().frames, 2);
  // Adjacent stripes always differ (both stripe codes).
  for (const StripeCode& code : {debruijn_stripe_code(defaults), pages_stripe_code(defaults)})
    for (std::size_t s = 1; s < code.colours.size(); ++s)
      EXPECT_NE(code.colours[s], code.colours[s - 1]);
}

// ---- Synthetic captures ----

// A camera looking at a tilted plane: camera pixel-centre coordinates map to projector
// coordinates by a homography (pixel-edge convention on both sides).
struct SyntheticCamera {
  cv::Matx33d camera_to_projector;
  cv::Size size;
  cv::Vec3d albedo{1, 1, 1};                 // per channel (R, G, B)
  double crosstalk = 0.0;                    // fraction of each channel leaking into its neighbours
  double blur_sigma = 0.0;                   // camera pixels
  double noise_sigma = 0.0;                  // grey levels
  double gamma = 1.0;                        // projector-camera response
  double ambient = 0.0;                      // grey levels
  int black_columns = 0;                     // camera columns [0, black_columns) see no surface
  cv::Range lit_columns = cv::Range::all();  // and only these columns see it
  std::uint32_t seed = 1;

  cv::Point2d truth(int x, int y) const {
    const cv::Vec3d p = camera_to_projector * cv::Vec3d(x + 0.5, y + 0.5, 1.0);
    return {p[0] / p[2], p[1] / p[2]};
  }

  std::vector<cv::Mat> capture(const std::vector<cv::Mat>& images) const {
    // OpenCV indexes pixel centres at integers: shift by half a pixel on both sides.
    const cv::Matx33d shift_in(1, 0, 0.5, 0, 1, 0.5, 0, 0, 1);
    const cv::Matx33d shift_out(1, 0, -0.5, 0, 1, -0.5, 0, 0, 1);
    const cv::Matx33d map = shift_out * camera_to_projector * shift_in;
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, noise_sigma);
    std::vector<cv::Mat> frames;
    for (const cv::Mat& image : images) {
      cv::Mat linear;
      image.convertTo(linear, CV_64F, 1.0 / 255.0);
      cv::pow(linear, gamma, linear);
      cv::Mat warped;
      cv::warpPerspective(linear, warped, cv::Mat(map), size,
                          cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT);
      if (blur_sigma > 0) cv::GaussianBlur(warped, warped, cv::Size(0, 0), blur_sigma);
      const int channels = warped.channels();
      cv::Mat frame(size, channels == 3 ? CV_8UC3 : CV_8UC1);
      for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x) {
          const bool surface =
              x >= black_columns &&
              (lit_columns == cv::Range::all() || (x >= lit_columns.start && x < lit_columns.end));
          if (channels == 1) {
            const double value = surface ? 255.0 * albedo[1] * warped.at<double>(y, x) : 0.0;
            frame.at<uchar>(y, x) = cv::saturate_cast<uchar>(value + ambient + noise(rng));
            continue;
          }
          const cv::Vec3d bgr = warped.at<cv::Vec3d>(y, x);
          const cv::Vec3d rgb(bgr[2], bgr[1], bgr[0]);
          cv::Vec3b out;
          for (int ch = 0; ch < 3; ++ch) {
            double light = rgb[ch];
            if (ch > 0) light += crosstalk * rgb[ch - 1];
            if (ch < 2) light += crosstalk * rgb[ch + 1];
            const double value = surface ? 255.0 * albedo[ch] * light : 0.0;
            out[2 - ch] = cv::saturate_cast<uchar>(value + ambient + noise(rng));
          }
          frame.at<cv::Vec3b>(y, x) = out;
        }
      frames.push_back(frame);
    }
    return frames;
  }
};

// A tilted plane seen by a 240 x 120 camera, about 1.05 projector pixels per camera pixel.
SyntheticCamera tilted_plane() {
  SyntheticCamera cam;
  cam.camera_to_projector = cv::Matx33d(1.02, 0.03, 4.0, -0.02, 1.0, 3.0, 2.0e-4, 1.0e-4, 1.0);
  cam.size = cv::Size(240, 120);
  cam.albedo = cv::Vec3d(0.9, 0.7, 0.55);
  cam.crosstalk = 0.05;
  cam.blur_sigma = 0.7;
  cam.noise_sigma = 2.0;
  cam.black_columns = 40;
  return cam;
}

struct SyntheticResult {
  Score score;
  int decoded_in_black = 0;  // decoded pixels well inside the black columns
};

SyntheticResult decode_synthetic(PatternKind kind, const PatternOptions& options,
                                 const SyntheticCamera& cam) {
  const auto pattern = make_pattern(kind, options);
  const DecodedMap map = pattern->decode(cam.capture(pattern->generate()));
  cv::Mat truth_u(cam.size, CV_64F), truth_v(cam.size, CV_64F);
  for (int y = 0; y < cam.size.height; ++y)
    for (int x = 0; x < cam.size.width; ++x) {
      const cv::Point2d p = cam.truth(x, y);
      truth_u.at<double>(y, x) = p.x, truth_v.at<double>(y, x) = p.y;
    }
  SyntheticResult result;
  result.score = score(map, truth_u, truth_v, pattern->traits());
  for (int y = 0; y < cam.size.height; ++y)
    for (int x = 0; x + 2 < cam.black_columns; ++x)
      if (map.confidence.at<double>(y, x) > 0) ++result.decoded_in_black;
  return result;
}

void print(const char* name, const SyntheticResult& r) {
  std::printf("%-26s decoded %6d  wrong %5d (%.4f)  rms %.3f  max %.3f  median %.3f  p95 %.3f\n",
              name, r.score.decoded, r.score.wrong, r.score.wrong_fraction(), r.score.rms,
              r.score.max_error, r.score.quantile(0.5), r.score.quantile(0.95));
}

TEST(OneShotSynthetic, DebruijnStripesOnATiltedColouredPlane) {
  const PatternOptions options = small_options(256, 128);
  const SyntheticResult r =
      decode_synthetic(PatternKind::kDebruijnStripes, options, tilted_plane());
  print("debruijn_stripes", r);
  // About 24 boundaries seen per row (200 lit camera columns / 8), 120 rows: measured 2840.
  EXPECT_GE(r.score.decoded, 2600);
  EXPECT_LE(r.score.wrong_fraction(), 0.002);
  EXPECT_LE(r.score.rms, 0.15);  // projector pixels; measured 0.087
  EXPECT_EQ(r.decoded_in_black, 0);
}

// Only a narrow band of the plane is lit (two or three stripes): too few transitions to place
// them in the sequence, so the decoder refuses rather than guesses; harsher noise and blur on the
// full plane still give no wrong stripe.
TEST(OneShotSynthetic, StripesRefuseANarrowBandAndSurviveHarshCaptures) {
  const PatternOptions options = small_options(256, 128);
  for (PatternKind kind : {PatternKind::kDebruijnStripes, PatternKind::kPagesDebruijn}) {
    for (int band : {10, 18, 26}) {
      SyntheticCamera cam = tilted_plane();
      cam.black_columns = 0;
      cam.lit_columns = cv::Range(100, 100 + band);
      const SyntheticResult r = decode_synthetic(kind, options, cam);
      std::printf("%s band %d: decoded %d wrong %d\n", to_string(kind), band, r.score.decoded,
                  r.score.wrong);
      EXPECT_EQ(r.score.wrong, 0) << to_string(kind) << " band " << band;
    }
    SyntheticCamera harsh = tilted_plane();
    harsh.noise_sigma = 5.0;
    harsh.blur_sigma = 1.2;
    harsh.crosstalk = 0.1;
    const SyntheticResult r = decode_synthetic(kind, options, harsh);
    print(to_string(kind), r);
    // Measured: debruijn_stripes 1981 decoded, none wrong; pages_debruijn 5004, none wrong.
    EXPECT_GE(r.score.decoded, kind == PatternKind::kDebruijnStripes ? 1800 : 4600);
    EXPECT_LE(r.score.wrong_fraction(), 0.005) << to_string(kind);
    EXPECT_LE(r.score.rms, 0.4) << to_string(kind);  // measured 0.26 and 0.30
    EXPECT_EQ(r.decoded_in_black, 0);
  }
}

TEST(OneShotSynthetic, PagesDebruijnOnATiltedColouredPlane) {
  const PatternOptions options = small_options(256, 128);
  const SyntheticResult r = decode_synthetic(PatternKind::kPagesDebruijn, options, tilted_plane());
  print("pages_debruijn", r);
  // Boundaries and peaks: measured 5535, 1.95 x debruijn_stripes' 2840 on the same capture.
  EXPECT_GE(r.score.decoded, 5000);
  EXPECT_LE(r.score.wrong_fraction(), 0.002);
  EXPECT_LE(r.score.rms, 0.25);  // measured 0.155
  EXPECT_EQ(r.decoded_in_black, 0);
}

TEST(OneShotSynthetic, MarrayOnATiltedColouredPlane) {
  PatternOptions options = small_options(256, 128);
  options.one_shot.marray_spacing = 12;
  const SyntheticResult r = decode_synthetic(PatternKind::kMarray, options, tilted_plane());
  print("marray", r);
  // 137 spots seen, 90 of them with their whole 3 x 3 window in view (measured).
  EXPECT_GE(r.score.decoded, 80);
  EXPECT_LE(r.score.wrong_fraction(), 0.02);
  EXPECT_LE(r.score.rms, 0.1);  // both axes pooled; measured 0.042
  EXPECT_EQ(r.decoded_in_black, 0);
}

TEST(OneShotSynthetic, GreyRampWithGammaAndAmbient) {
  PatternOptions options = small_options(256, 128);
  options.one_shot.gamma = 2.2;
  options.one_shot.grey_ramp_black_frame = true;
  SyntheticCamera cam = tilted_plane();
  cam.gamma = 2.2;
  cam.ambient = 10;
  const SyntheticResult r = decode_synthetic(PatternKind::kGreyRamp, options, cam);
  print("grey_ramp", r);
  // Dense: every lit pixel (200 x 120 = 24000). Direct coding is noise-bound: noise of 2 grey
  // levels through gamma 2.2 gives errors of several columns where the wedge is dark (measured
  // median 2.39, 95th percentile 11.8).
  EXPECT_GE(r.score.decoded, 23500);
  EXPECT_LE(r.score.quantile(0.5), 3.5);
  EXPECT_LE(r.score.quantile(0.95), 16.0);
  EXPECT_EQ(r.decoded_in_black, 0);
  // Without noise the ambient removal and the gamma inversion leave the 8-bit quantisation.
  cam.noise_sigma = 0;
  const SyntheticResult clean = decode_synthetic(PatternKind::kGreyRamp, options, cam);
  print("grey_ramp, no noise", clean);
  EXPECT_LE(clean.score.quantile(0.5), 0.6);
  EXPECT_LE(clean.score.quantile(0.95), 2.0);  // measured 1.26
  EXPECT_EQ(clean.decoded_in_black, 0);
}

TEST(OneShotSynthetic, RainbowNeedsTheWhiteReferenceOnAColouredSurface) {
  PatternOptions options = small_options(256, 128);
  const SyntheticResult plain = decode_synthetic(PatternKind::kRainbow, options, tilted_plane());
  print("rainbow", plain);
  options.one_shot.rainbow_white_reference = true;
  const SyntheticResult referenced =
      decode_synthetic(PatternKind::kRainbow, options, tilted_plane());
  print("rainbow + white reference", referenced);
  // Dense (200 x 120 lit pixels); the coloured surface shifts the hue: wrong columns (measured
  // median 10.8), which the white reference removes, leaving crosstalk and noise (measured median
  // 1.93, 95th percentile 4.4).
  EXPECT_GE(plain.score.decoded, 23500);
  EXPECT_GE(plain.score.quantile(0.5), 5.0);
  EXPECT_GE(referenced.score.decoded, 23500);
  EXPECT_LE(referenced.score.quantile(0.5), 2.5);
  EXPECT_LE(referenced.score.quantile(0.95), 6.0);
  EXPECT_EQ(plain.decoded_in_black, 0);
  EXPECT_EQ(referenced.decoded_in_black, 0);
}

// The sparse kinds on the tilted plane seen at other scales (projector pixels per camera pixel
// from 0.5 to 1.6; the camera covers the same part of the pattern). Measured (decoded, RMS):
//   scale  debruijn_stripes  pages_debruijn  marray
//   0.50   6488  0.044       12681  0.108    112  0.021
//   0.75   4311  0.048        8446  0.139    111  0.031
//   1.30   2496  0.161        4895  0.207    111  0.054
//   1.60   2028  0.236        3949  0.261    108  0.080
// none wrong.
TEST(OneShotSynthetic, SparseKindsAcrossViewScales) {
  for (double scale : {0.5, 0.75, 1.3, 1.6}) {
    SyntheticCamera cam = tilted_plane();
    cam.camera_to_projector = cv::Matx33d(1.02 * scale, 0.03 * scale, 4.0, -0.02 * scale, scale,
                                          3.0, 2.0e-4 * scale, 1.0e-4 * scale, 1.0);
    cam.size = cv::Size(static_cast<int>(250 / scale), static_cast<int>(125 / scale));
    cam.black_columns = static_cast<int>(30 / scale);
    PatternOptions options = small_options(256, 128);
    options.one_shot.marray_spacing = 12;
    const SyntheticResult zhang = decode_synthetic(PatternKind::kDebruijnStripes, options, cam);
    const SyntheticResult pages = decode_synthetic(PatternKind::kPagesDebruijn, options, cam);
    const SyntheticResult marray = decode_synthetic(PatternKind::kMarray, options, cam);
    for (const auto* r : {&zhang, &pages, &marray}) {
      EXPECT_LE(r->score.wrong_fraction(), 0.002) << "scale " << scale;
      EXPECT_EQ(r->decoded_in_black, 0) << "scale " << scale;
    }
    EXPECT_GE(zhang.score.decoded, 1800) << "scale " << scale;
    EXPECT_GE(pages.score.decoded, 1.6 * zhang.score.decoded) << "scale " << scale;
    EXPECT_GE(marray.score.decoded, 95) << "scale " << scale;
    EXPECT_LE(zhang.score.rms, 0.3) << "scale " << scale;
    EXPECT_LE(pages.score.rms, 0.45) << "scale " << scale;
    EXPECT_LE(marray.score.rms, 0.12) << "scale " << scale;
  }
}

// pages_debruijn on stripes wide in camera pixels (about 24-27 px per stripe): the flat tops of
// the raised cosines must still give their peaks (stripe_decode.hpp, step 5: a scale-free test).
// The peaks are the decoded pixels whose true column is within w / 4 of a stripe centre, counted
// against the centres of inner stripes that the lit part of each row crosses.
// Measured: 1394 of 1400 peaks (RMS 0.072) and 480 of 480 (RMS 0.133), none wrong; the former
// rule (a Blais-Rioux curvature step >= min_signal) found 626 (RMS 0.19) and 282 (RMS 0.31).
struct PeakCount {
  int centres = 0, peaks = 0, wrong = 0;
  double peak_rms = 0;  // projector pixels
};

PeakCount count_peaks(const PatternOptions& options, const SyntheticCamera& cam) {
  const auto pattern = make_pattern(PatternKind::kPagesDebruijn, options);
  const DecodedMap map = pattern->decode(cam.capture(pattern->generate()));
  const double w = options.one_shot.stripe_width;
  const int stripes = static_cast<int>(pages_stripe_code(options).colours.size());
  PeakCount count;
  double sum = 0;
  for (int y = 0; y < cam.size.height; ++y)
    for (int x = cam.black_columns; x < cam.size.width; ++x) {
      const double truth = cam.truth(x, y).x;
      if (x + 1 < cam.size.width) {
        const double next = cam.truth(x + 1, y).x;
        for (int k = 1; k + 1 < stripes; ++k)
          if ((k + 0.5) * w > truth && (k + 0.5) * w <= next) ++count.centres;
      }
      if (!(map.confidence.at<double>(y, x) > 0)) continue;
      const double error = map.u.at<double>(y, x) - truth;
      if (!(std::abs(error) <= w)) {
        ++count.wrong;
        continue;
      }
      const double phase = truth / w - std::floor(truth / w);
      if (phase < 0.25 || phase > 0.75) continue;  // an edge
      ++count.peaks;
      sum += error * error;
    }
  count.peak_rms = count.peaks > 0 ? std::sqrt(sum / count.peaks) : 0.0;
  return count;
}

TEST(OneShotSynthetic, PagesKeepsThePeaksOfWideStripes) {
  struct Case {
    int stripe_width;
    double scale;  // projector pixels per camera pixel
  };
  for (const Case c : {Case{16, 0.6}, Case{24, 1.0}}) {
    SyntheticCamera cam = tilted_plane();
    const double s = c.scale;
    cam.camera_to_projector =
        cv::Matx33d(1.02 * s, 0.03 * s, 4.0, -0.02 * s, s, 3.0, 2.0e-4 * s, 1.0e-4 * s, 1.0);
    cam.size = cv::Size(static_cast<int>(250 / s), static_cast<int>(60 / s));
    cam.black_columns = 0;
    PatternOptions options = small_options(256, 64);
    options.one_shot.stripe_width = c.stripe_width;
    const PeakCount n = count_peaks(options, cam);
    std::printf(
        "pages_debruijn w %d, %.1f camera px per stripe: centres %d peaks %d (%.3f) wrong %d "
        "peak rms %.3f\n",
        c.stripe_width, c.stripe_width / s, n.centres, n.peaks,
        static_cast<double>(n.peaks) / n.centres, n.wrong, n.peak_rms);
    EXPECT_GE(n.peaks, 0.9 * n.centres) << "stripe width " << c.stripe_width;
    EXPECT_LE(n.peaks, n.centres) << "stripe width " << c.stripe_width;
    EXPECT_EQ(n.wrong, 0) << "stripe width " << c.stripe_width;
    EXPECT_LE(n.peak_rms, 0.2) << "stripe width " << c.stripe_width;  // projector pixels
  }
}

// ---- Bad input ----

void expect_invalid(PatternKind kind, const PatternOptions& options, const std::string& field) {
  try {
    make_pattern(kind, options);
    ADD_FAILURE() << to_string(kind) << ": accepted bad " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(OneShotBadInput, OptionsNameTheirField) {
  // A valid option set first, so that the refusals below can fail.
  for (PatternKind kind : kOneShotKinds)
    EXPECT_NO_THROW(make_pattern(kind, small_options(256, 128)));
  struct Case {
    PatternKind kind;
    std::function<void(OneShotOptions&)> edit;
    const char* field;
  };
  const Case cases[] = {
      {PatternKind::kDebruijnStripes, [](OneShotOptions& o) { o.stripe_width = 1; },
       "one_shot.stripe_width"},
      {PatternKind::kDebruijnStripes, [](OneShotOptions& o) { o.debruijn_symbols = 6; },
       "one_shot.debruijn_symbols"},
      {PatternKind::kDebruijnStripes, [](OneShotOptions& o) { o.debruijn_order = 7; },
       "one_shot.debruijn_order"},
      {PatternKind::kPagesDebruijn, [](OneShotOptions& o) { o.pages_hues = 2; },
       "one_shot.pages_hues"},
      {PatternKind::kPagesDebruijn,
       [](OneShotOptions& o) {
         o.pages_hues = 6;
         o.pages_order = 7;
       },
       "one_shot.pages_order"},
      {PatternKind::kPagesDebruijn, [](OneShotOptions& o) { o.stripe_width = 3; },
       "one_shot.stripe_width"},
      {PatternKind::kMarray, [](OneShotOptions& o) { o.marray_window = 4; },
       "one_shot.marray_window"},
      {PatternKind::kPagesDebruijn, [](OneShotOptions& o) { o.pages_border_level = 0.95; },
       "one_shot.pages_border_level"},
      {PatternKind::kMarray, [](OneShotOptions& o) { o.marray_colours = 9; },
       "one_shot.marray_colours"},
      {PatternKind::kMarray, [](OneShotOptions& o) { o.marray_spacing = 100; },
       "one_shot.marray_spacing"},
      {PatternKind::kGreyRamp, [](OneShotOptions& o) { o.gamma = 0.0; }, "one_shot.gamma"},
      {PatternKind::kRainbow, [](OneShotOptions& o) { o.min_signal = 0.0; }, "one_shot.min_signal"},
  };
  for (const Case& c : cases) {
    PatternOptions o = small_options(256, 128);
    c.edit(o.one_shot);
    expect_invalid(c.kind, o, c.field);
  }
}

TEST(OneShotBadInput, FramesAreChecked) {
  const PatternOptions o = small_options(256, 128);
  for (PatternKind kind : kOneShotKinds) {
    const auto pattern = make_pattern(kind, o);
    std::vector<cv::Mat> frames = pattern->generate();
    std::vector<cv::Mat> too_many = frames;
    too_many.push_back(frames[0]);
    EXPECT_THROW(pattern->decode(too_many), std::invalid_argument) << to_string(kind);
    EXPECT_THROW(pattern->decode({}), std::invalid_argument) << to_string(kind);
    if (pattern->traits().colour) {
      std::vector<cv::Mat> grey(frames.size());
      for (std::size_t i = 0; i < frames.size(); ++i)
        cv::cvtColor(frames[i], grey[i], cv::COLOR_BGR2GRAY);
      try {
        pattern->decode(grey);
        ADD_FAILURE() << to_string(kind) << ": decoded grey frames";
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("colour"), std::string::npos) << e.what();
      }
    }
  }
}

}  // namespace
}  // namespace slvs
