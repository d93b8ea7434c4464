// The scan pipeline (coded/scan.hpp) on scenarios/scan_plane.toml and scan_sphere.toml: every
// pattern kind end to end, the Gray-code family's accuracy at the scenario's own resolution,
// OpenCV's GrayCodePattern decoding of the scan's own frames, exact triangulation of the ground
// truth, the effect of a projector calibration error, decode_frames against run_scan, bad input.
//
// Cheap: most cases use the scenario shrunk to a 320 x 240 camera of the same field of view
// (fx 480) with supersampling 1; only the Gray family's accuracy goal runs at 640 x 480,
// supersampling 2 (about 6 s of the file's 7).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>
#include <opencv2/structured_light/graycodepattern.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include <slvs/coded/scan.hpp>
#include <slvs/coded/triangulate.hpp>
#include <slvs/scenario/scenario_toml.hpp>

#include "coded_builders.hpp"

namespace slvs {
namespace {

using slvs::testing::invalid_argument_of;

const std::string kPlane = std::string(SLVS_SOURCE_DIR) + "/scenarios/scan_plane.toml";
const std::string kSphere = std::string(SLVS_SOURCE_DIR) + "/scenarios/scan_sphere.toml";

// The scenario's camera at half resolution, same field of view; one ray per camera pixel.
const std::vector<std::string> kSmall = {
    "camera.width=320", "camera.height=240", "camera.fx=480",       "camera.fy=480",
    "camera.u0=160",    "camera.v0=120",     "scan.supersampling=1"};

std::vector<std::string> small_with(std::vector<std::string> extra) {
  std::vector<std::string> o = kSmall;
  o.insert(o.end(), extra.begin(), extra.end());
  return o;
}

std::string pattern_key(PatternKind kind) {
  return std::string("scan.pattern=\"") + to_string(kind) + "\"";
}

ScanSystem system_of(const std::string& file, const std::vector<std::string>& overrides) {
  return build_scan_system(load_scenario_file(file, overrides));
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The shrunk plane scan of each kind, computed once.
const ScanResult& small_plane_scan(PatternKind kind) {
  static std::map<PatternKind, ScanResult> cache;
  auto it = cache.find(kind);
  if (it == cache.end())
    it = cache.emplace(kind, run_scan(system_of(kPlane, small_with({pattern_key(kind)})))).first;
  return it->second;
}

void print_summary(const char* label, const ScanSummary& s) {
  std::printf(
      "%-18s %-16s frames %2d decoded %6ld points %6ld coverage %.3f wrong %.5f (%ld) rms %.3f "
      "mm max %.3f mm rms_all %.3f mm\n",
      label, to_string(s.pattern), s.frames, s.decoded, s.points, s.coverage, s.wrong_codes,
      s.wrong, s.rms_error_mm, s.max_error_mm, s.rms_error_all_mm);
}

bool is_gray_family(PatternKind k) {
  return k == PatternKind::kBinary || k == PatternKind::kGray || k == PatternKind::kNaryGray ||
         k == PatternKind::kGrayPhaseShift || k == PatternKind::kLineShift ||
         k == PatternKind::kOpencvGray;
}

// ---- 1. every kind on the plane --------------------------------------------------------------

// Gray-code family (binary, gray, nary_gray, gray_phase_shift, line_shift, opencv_gray): the
// issue's goal, below 1 mm RMS on scan_plane as it is (640 x 480, supersampling 2). Measured:
//   rms binary 0.582 mm, gray 0.749, nary_gray 0.747, gray_phase_shift 0.122, line_shift 0.202,
//   opencv_gray 0.999 (OpenCV's rules accept the pixels on a stripe border, one code off: the
//   margin to the goal is 0.1 %); no wrong code in any (0 of 165k..307k decoded pixels);
//   coverage 0.536, 0.715, 0.711, 1.000, 1.000, 0.914.
// The other kinds on the shrunk plane (320 x 240, supersampling 1):
//   located features (debruijn_stripes, marray, pages_debruijn): no wrong code (0 of 10.5k, 289,
//     13.8k decoded), rms 0.43, 0.24, 0.51 mm, coverage 0.137, 0.004, 0.180;
//   direct codes, noise-limited (one grey level of the ramp spans 4 projector pixels, the read and
//     shot noise a few levels): grey_ramp 0.966 wrong (and a +27 px ambient bias on average
//     without its black frame), rainbow 0.761 wrong (sd of u 3.5 px against a 1-px code width).
struct KindBounds {
  double max_wrong_codes;
  double min_coverage;
  double max_rms_mm;  // correct codes
};

KindBounds bounds_of(PatternKind kind) {
  switch (kind) {
    case PatternKind::kBinary:
      return {1e-4, 0.5, 1.0};
    case PatternKind::kGray:
    case PatternKind::kNaryGray:
      return {1e-4, 0.65, 1.0};
    case PatternKind::kGrayPhaseShift:
      return {1e-4, 0.99, 0.2};
    case PatternKind::kLineShift:
      return {1e-4, 0.99, 0.3};
    case PatternKind::kOpencvGray:
      return {1e-4, 0.85, 1.0};
    case PatternKind::kDebruijnStripes:
      return {0.01, 0.1, 1.0};
    case PatternKind::kMarray:
      return {0.01, 0.002, 1.0};
    case PatternKind::kPagesDebruijn:
      return {0.01, 0.15, 1.0};
    case PatternKind::kGreyRamp:
      return {0.98, 0.99, 10.0};
    case PatternKind::kRainbow:
      return {0.80, 0.99, 3.0};
  }
  return {0.0, 1.0, 0.0};
}

TEST(ScanPlane, EveryPatternKindDecodes) {
  for (const PatternKind kind : all_pattern_kinds()) {
    SCOPED_TRACE(to_string(kind));
    const bool full = is_gray_family(kind);
    const ScanSystem system = full ? system_of(kPlane, {pattern_key(kind)})
                                   : system_of(kPlane, small_with({pattern_key(kind)}));
    const ScanResult r = full ? run_scan(system) : small_plane_scan(kind);
    const ScanSummary& s = r.summary;
    print_summary(full ? "plane 640x480 ss2" : "plane 320x240 ss1", s);
    const PatternTraits traits = make_pattern(kind, system.pattern)->traits();
    EXPECT_EQ(s.pattern, kind);
    EXPECT_EQ(s.frames, traits.frames);
    EXPECT_EQ(r.frames.size(), r.patterns.size());
    EXPECT_EQ(s.projector_width, 1024);
    EXPECT_EQ(s.projector_height, 768);
    EXPECT_TRUE(s.has_truth);
    EXPECT_GT(s.decoded, 0);
    EXPECT_GT(s.points, 0);
    EXPECT_EQ(long(r.correspondences.size()), s.decoded);
    // The plane fills the view and the projector lights most of it.
    EXPECT_GT(s.lit_pixels, system.model_camera.width * system.model_camera.height * 9 / 10);
    const KindBounds b = bounds_of(kind);
    EXPECT_LE(s.wrong_codes, b.max_wrong_codes);
    EXPECT_GE(s.coverage, b.min_coverage);
    EXPECT_LT(s.rms_error_mm, b.max_rms_mm);
  }
}

// ---- 2. OpenCV decodes the scan's opencv_gray frames ----------------------------------------

TEST(ScanPlane, OpencvGrayFramesDecodedByOpenCV) {
  // A grey camera: OpenCV's getProjPixel reads CV_8UC1 frames. Noise as in the scenario.
  const ScanSystem system = system_of(
      kPlane, small_with({pattern_key(PatternKind::kOpencvGray), "scan.camera=\"grey\""}));
  ASSERT_GT(system.render.read_noise, 0.0);
  const ScanResult r = run_scan(system);
  ASSERT_EQ(r.frames.size(), 42u);
  ASSERT_EQ(r.frames[0].type(), CV_8UC1);
  cv::structured_light::GrayCodePattern::Params params;
  params.width = system.pattern.width;
  params.height = system.pattern.height;
  const auto opencv = cv::structured_light::GrayCodePattern::create(params);
  const std::vector<cv::Mat> pattern_images(r.frames.begin(), r.frames.end() - 2);
  const cv::Mat& white = r.frames[r.frames.size() - 2];
  const cv::Mat& black = r.frames.back();
  long theirs = 0, agree = 0, ours_only = 0;
  for (int y = 0; y < white.rows; ++y)
    for (int x = 0; x < white.cols; ++x) {
      // OpenCV's shadow mask (computeShadowMasks, private): |white - black| > blackThreshold 40.
      const bool lit = std::abs(int(white.at<uchar>(y, x)) - int(black.at<uchar>(y, x))) > 40;
      cv::Point q;
      const bool decoded = lit && !opencv->getProjPixel(pattern_images, x, y, q);
      const bool ours = std::isfinite(r.decoded.u.at<double>(y, x));
      if (!decoded) {
        ours_only += ours;
        continue;
      }
      ++theirs;
      if (ours && r.decoded.u.at<double>(y, x) == q.x + 0.5 &&
          r.decoded.v.at<double>(y, x) == q.y + 0.5)
        ++agree;
    }
  const double agreement = double(agree) / double(theirs);
  std::printf(
      "opencv_gray scan frames: OpenCV decodes %ld pixels, ours agree on %.5f, ours only "
      "%ld\n",
      theirs, agreement, ours_only);
  EXPECT_GT(theirs, 320 * 240 / 2);
  EXPECT_GE(agreement, 0.99);
  EXPECT_LE(ours_only, theirs / 100);
}

// ---- 3. the truth triangulates to the truth ---------------------------------------------------

// Over the lit pixels of an error-free scenario: the largest |X - X_true| (m) of the column
// triangulation of the true u and of the ray triangulation of the true (u, v).
struct TruthTriangulation {
  double column_max = 0.0, rays_max = 0.0;
  long lit = 0, failed = 0;
};

TruthTriangulation triangulate_truth(const ScanSystem& system) {
  const PatternRenderer renderer(system.truth, system.render);
  const PatternTruth& t = renderer.truth();
  TruthTriangulation out;
  for (int row = 0; row < t.u.rows; ++row)
    for (int col = 0; col < t.u.cols; ++col) {
      if (t.light.at<std::uint8_t>(row, col) != std::uint8_t(PixelLight::kLit)) continue;
      ++out.lit;
      const Vec2<double> px(col + 0.5, row + 0.5);
      const double u = t.u.at<double>(row, col), v = t.v.at<double>(row, col);
      const cv::Vec3d P = t.point.at<cv::Vec3d>(row, col);
      const Eigen::Vector3d X(P[0], P[1], P[2]);
      const auto column = triangulate_column(system.model_camera, system.model_projector, px, u);
      const auto rays =
          triangulate_rays(system.model_camera, system.model_projector, px, Vec2<double>(u, v));
      if (!column.ok() || !rays.ok()) {
        ++out.failed;
        continue;
      }
      out.column_max = std::max(out.column_max, (column.point - X).norm());
      out.rays_max = std::max(out.rays_max, (rays.point - X).norm());
    }
  return out;
}

TEST(ScanTriangulation, TruthCoordinatesGiveTheTruePoints) {
  for (const std::string& file : {kPlane, kSphere}) {
    SCOPED_TRACE(file);
    const TruthTriangulation t = triangulate_truth(system_of(file, kSmall));
    std::printf("%s: %ld lit pixels, max error column %.3g m, rays %.3g m\n", file.c_str(), t.lit,
                t.column_max, t.rays_max);
    EXPECT_GT(t.lit, 10000);
    EXPECT_EQ(t.failed, 0);
    EXPECT_LE(t.column_max, 1e-9);
    EXPECT_LE(t.rays_max, 1e-9);
  }
  // The same with a true projector 2 px off in u0: the nominal models no longer reproduce it.
  const TruthTriangulation off =
      triangulate_truth(system_of(kPlane, small_with({"errors.projector_u0_offset=2.0"})));
  EXPECT_GT(off.column_max, 1e-3);
  EXPECT_GT(off.rays_max, 1e-3);
}

// ---- 4. a projector calibration error ---------------------------------------------------------

// The true projector's u0 is 2 px right of the nominal one: a decoded (true) u_p is 2 px off for
// the nominal model, so each point moves by 2 * dX/du_p (triangulate.hpp's Jacobian), whose depth
// part is 2 * depth_per_pixel. gray_phase_shift: its own error (0.13 mm) is far below that.
TEST(ScanCalibration, ProjectorPrincipalPointOffsetGrowsTheErrorToFirstOrder) {
  const ScanSummary& exact = small_plane_scan(PatternKind::kGrayPhaseShift).summary;
  const ScanSystem system = system_of(kPlane, small_with({pattern_key(PatternKind::kGrayPhaseShift),
                                                          "errors.projector_u0_offset=2.0"}));
  const ScanResult r = run_scan(system);
  double sum_depth2 = 0.0, sum_point2 = 0.0;
  long n = 0;
  for (const ScanCorrespondence& c : r.correspondences) {
    if (c.wrong_code || !c.triangulated || !c.lit) continue;
    const auto t = triangulate_column(system.model_camera, system.model_projector,
                                      Vec2<double>(c.cam_col + 0.5, c.cam_row + 0.5), c.u);
    ASSERT_TRUE(t.ok());
    const double depth_mm = 1000.0 * 2.0 * t.depth_per_pixel;
    const double point_mm = 1000.0 * 2.0 * t.point_per_pixel.norm();
    sum_depth2 += depth_mm * depth_mm, sum_point2 += point_mm * point_mm, ++n;
  }
  ASSERT_GT(n, 50000);
  const double first_order_depth = std::sqrt(sum_depth2 / double(n));
  const double first_order_point = std::sqrt(sum_point2 / double(n));
  std::printf(
      "u0 + 2 px: rms %.3f mm (without: %.3f mm); first order: depth %.3f mm, 3D %.3f mm; "
      "wrong codes %.5f\n",
      r.summary.rms_error_mm, exact.rms_error_mm, first_order_depth, first_order_point,
      r.summary.wrong_codes);
  EXPECT_LT(exact.rms_error_mm, 0.2);
  EXPECT_LE(r.summary.wrong_codes, 1e-4);  // the decoding is unchanged: the truth moved with it
  EXPECT_GE(r.summary.rms_error_mm, first_order_depth);
  EXPECT_GE(r.summary.rms_error_mm - exact.rms_error_mm, 0.95 * first_order_depth);
  // First order in 3D, to within the decoding error and the second-order terms (5 %).
  EXPECT_NEAR(r.summary.rms_error_mm, first_order_point, 0.05 * first_order_point);
}

// ---- 5. decode_frames on the scan's frames --------------------------------------------------

// Equal maps, NaN where the other is NaN.
void expect_same_map(const cv::Mat& a, const cv::Mat& b, const char* name) {
  ASSERT_EQ(a.size(), b.size()) << name;
  long differ = 0;
  for (int r = 0; r < a.rows; ++r)
    for (int c = 0; c < a.cols; ++c) {
      const double x = a.at<double>(r, c), y = b.at<double>(r, c);
      if (!(x == y || (std::isnan(x) && std::isnan(y)))) ++differ;
    }
  EXPECT_EQ(differ, 0) << name;
}

// The projector sits beside the camera along x: its rows are (nearly) epipolar planes and carry
// almost no depth, so a row code triangulated alone is ill-conditioned. The scan refuses the
// points whose first-order depth error per projector pixel exceeds scan.max_depth_per_pixel
// (5 cm / px by default; columns here: about 3 mm / px) and keeps the well-conditioned ones.
// Measured (320 x 240, gray_phase_shift): columns 0 refused; rows about 86 % refused, the
// rest at about 1.4 mm RMS; without the gate (a limit of 1e9 m / px) rows reach an RMS of
// hundreds of mm.
TEST(ScanTriangulation, IllConditionedRowsAreRefused) {
  const auto scan = [](const std::vector<std::string>& extra) {
    std::vector<std::string> keys = {pattern_key(PatternKind::kGrayPhaseShift)};
    keys.insert(keys.end(), extra.begin(), extra.end());
    return run_scan(system_of(kPlane, small_with(keys))).summary;
  };
  const ScanSummary columns = scan({});
  EXPECT_EQ(columns.ill_conditioned, 0);
  EXPECT_LT(columns.rms_error_mm, 1.0);
  const ScanSummary rows = scan({"scan.axes=\"rows\""});
  EXPECT_GT(rows.ill_conditioned, rows.decoded / 2);  // most of the row code is refused
  // Every decoded pixel is a point or refused as ill-conditioned, but for the few whose
  // triangulation fails otherwise (measured 8 of 76,800: outside the projector image).
  EXPECT_LE(rows.points + rows.ill_conditioned, rows.decoded);
  EXPECT_GE(rows.points + rows.ill_conditioned, 0.999 * double(rows.decoded));
  EXPECT_LT(rows.max_error_mm, 50.0);  // the kept points: at most 1 px x 5 cm / px, and more
  const ScanSummary ungated = scan({"scan.axes=\"rows\"", "scan.max_depth_per_pixel=1e9"});
  EXPECT_EQ(ungated.ill_conditioned, 0);
  EXPECT_GT(ungated.rms_error_mm, 10.0 * rows.rms_error_mm);  // the gate is what bounds it
}

TEST(ScanDecodeFrames, TheScansOwnFramesGiveTheScansMapAndPoints) {
  for (const PatternKind kind : {PatternKind::kGray, PatternKind::kDebruijnStripes}) {
    SCOPED_TRACE(to_string(kind));
    const ScanSystem system = system_of(kPlane, small_with({pattern_key(kind)}));
    const ScanResult& scan = small_plane_scan(kind);
    const ScanResult d = decode_frames(system, scan.frames);
    expect_same_map(d.decoded.u, scan.decoded.u, "u");
    expect_same_map(d.decoded.v, scan.decoded.v, "v");
    expect_same_map(d.decoded.confidence, scan.decoded.confidence, "confidence");
    ASSERT_EQ(d.correspondences.size(), scan.correspondences.size());
    long differ = 0;
    for (std::size_t i = 0; i < d.correspondences.size(); ++i) {
      const ScanCorrespondence &a = d.correspondences[i], &b = scan.correspondences[i];
      if (a.cam_col != b.cam_col || a.cam_row != b.cam_row || a.triangulated != b.triangulated ||
          a.point != b.point)
        ++differ;
      EXPECT_TRUE(std::isnan(a.true_u) && std::isnan(a.error_mm)) << i;
      EXPECT_FALSE(a.wrong_code) << i;
    }
    EXPECT_EQ(differ, 0);
    EXPECT_FALSE(d.summary.has_truth);
    EXPECT_TRUE(d.truth.u.empty());
    EXPECT_EQ(d.summary.decoded, scan.summary.decoded);
    EXPECT_EQ(d.summary.points, scan.summary.points);
    EXPECT_TRUE(std::isnan(d.summary.coverage) && std::isnan(d.summary.rms_error_mm));
  }
}

// ---- 6. bad input -----------------------------------------------------------------------------

TEST(ScanBadInput, ScenarioKeysAreNamed) {
  // A colour pattern needs a colour camera.
  EXPECT_EQ(invalid_argument_of(
                [] { system_of(kPlane, small_with({pattern_key(PatternKind::kNaryGray)})); }),
            "");
  EXPECT_TRUE(contains(invalid_argument_of([] {
                         system_of(kPlane, small_with({pattern_key(PatternKind::kNaryGray),
                                                       "scan.camera=\"grey\""}));
                       }),
                       "scan.camera"));
  EXPECT_EQ(
      invalid_argument_of([] {
        system_of(kPlane, small_with({pattern_key(PatternKind::kGray), "scan.camera=\"grey\""}));
      }),
      "");

  // A projector turned away lights nothing the camera sees (checked when rendering).
  const ScanSystem away =
      system_of(kPlane, small_with({"projector.rotation_deg=[0.0, 120.0, 0.0]"}));
  const std::string away_message = invalid_argument_of([&] { run_scan(away); });
  EXPECT_EQ(away_message.rfind("projector: the projector does not light", 0), 0u) << away_message;

  // Pattern options carry the [scan] key's name.
  const auto error_of = [](PatternKind kind, const std::string& key) {
    return invalid_argument_of([&] { system_of(kPlane, small_with({pattern_key(kind), key})); });
  };
  EXPECT_EQ(error_of(PatternKind::kGrayPhaseShift, "scan.period=8"), "");
  const std::string period = error_of(PatternKind::kGrayPhaseShift, "scan.period=7");
  EXPECT_EQ(period.rfind("scan.period", 0), 0u) << period;
  EXPECT_EQ(error_of(PatternKind::kDebruijnStripes, "scan.stripe_width=2"), "");
  const std::string stripe = error_of(PatternKind::kDebruijnStripes, "scan.stripe_width=1");
  EXPECT_EQ(stripe.rfind("scan.stripe_width", 0), 0u) << stripe;
}

TEST(ScanBadInput, DecodeFramesOfTheWrongSizeOrCount) {
  const ScanSystem system = system_of(kPlane, small_with({pattern_key(PatternKind::kGray)}));
  const std::vector<cv::Mat>& frames = small_plane_scan(PatternKind::kGray).frames;
  EXPECT_EQ(invalid_argument_of([&] { decode_frames(system, frames); }), "");

  std::vector<cv::Mat> resized;
  for (const cv::Mat& f : frames) {
    cv::Mat g;
    cv::resize(f, g, cv::Size(160, 120));
    resized.push_back(g);
  }
  EXPECT_TRUE(
      contains(invalid_argument_of([&] { decode_frames(system, resized); }), "frames: 160x120"));
  std::vector<cv::Mat> one_resized = frames;
  one_resized[5] = resized[5];
  EXPECT_TRUE(
      contains(invalid_argument_of([&] { decode_frames(system, one_resized); }), "160x120"));

  std::vector<cv::Mat> fewer(frames.begin(), frames.end() - 1);
  const std::string count = invalid_argument_of([&] { decode_frames(system, fewer); });
  EXPECT_TRUE(contains(count, "expected 12 frames, got 11")) << count;
  EXPECT_NE(invalid_argument_of([&] { decode_frames(system, {}); }), "");

  // Grey frames for a colour pattern.
  const ScanSystem nary = system_of(kPlane, small_with({pattern_key(PatternKind::kNaryGray)}));
  const std::vector<cv::Mat>& colour = small_plane_scan(PatternKind::kNaryGray).frames;
  EXPECT_EQ(invalid_argument_of([&] { decode_frames(nary, colour); }), "");
  std::vector<cv::Mat> grey;
  for (const cv::Mat& f : colour) {
    cv::Mat g;
    cv::cvtColor(f, g, cv::COLOR_BGR2GRAY);
    grey.push_back(g);
  }
  EXPECT_TRUE(contains(invalid_argument_of([&] { decode_frames(nary, grey); }), "colour"));
}

}  // namespace
}  // namespace slvs
