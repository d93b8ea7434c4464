// run_scan / decode_frames: the scan of coded/scan.hpp.
#include <slvs/coded/scan.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <regex>
#include <stdexcept>

#include <slvs/coded/triangulate.hpp>
#include <slvs/servo/servo_system.hpp>

namespace slvs::inline coded {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::Matrix3d rotation_deg(const Eigen::Vector3d& r) {
  return so3_exp<double>(r * kDegToRad);
}

// A checker of two reflectances as a texture: squares of `side` m on world (x_w, y_w). 32 texels
// per square, so the bilinear blur of the renderer's texture lookup spans 1/32 of a square.
cv::Mat checker_texture(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  constexpr int kTexels = 32;
  cv::Mat t(2 * kTexels, 2 * kTexels, CV_8UC3);
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c) {
      const Eigen::Vector3d& k = ((r / kTexels + c / kTexels) % 2 == 0) ? a : b;
      t.at<cv::Vec3b>(r, c) = cv::Vec3b(cv::saturate_cast<uchar>(255.0 * k.z()),
                                        cv::saturate_cast<uchar>(255.0 * k.y()),
                                        cv::saturate_cast<uchar>(255.0 * k.x()));
    }
  return t;
}

void check_reflectance(const std::string& key, const Eigen::Vector3d& k) {
  for (int i = 0; i < 3; ++i)
    if (!(k(i) <= 1.0))
      throw std::invalid_argument(key + "[" + std::to_string(i) +
                                  "]: a checker reflectance must be <= 1, got " +
                                  std::to_string(k(i)));
}

// The distance from the projector centre to where the camera's optical axis meets the surface
// (the renderer's reference distance: a white pixel there reads projector_gain * K head-on), or
// 1 m when the axis misses it.
double reference_distance(const PatternScene& scene) {
  const Surface<double> surface_c = pulled_back(scene.surface_world, scene.world_from_camera);
  const RayHit<double> hit = intersect(surface_c, Eigen::Vector3d(Eigen::Vector3d::Zero()),
                                       Eigen::Vector3d(Eigen::Vector3d::UnitZ()));
  if (hit.status != RayHitStatus::kHit) return 1.0;
  return (Eigen::Vector3d(0.0, 0.0, hit.mu) - scene.projector.centre()).norm();
}

// Triangulates every decoded pixel with the nominal models; judges them against the truth when
// there is one.
void triangulate_and_judge(const ScanSystem& system, const Pattern& pattern, ScanResult& r) {
  const PatternTraits traits = pattern.traits();
  const bool has_truth = !r.truth.u.empty();
  const cv::Mat& U = r.decoded.u;
  const cv::Mat& V = r.decoded.v;
  std::vector<double> errors;
  double sum2 = 0.0, sum2_all = 0.0;
  long n_all = 0;
  ScanSummary& s = r.summary;
  for (int row = 0; row < U.rows; ++row) {
    for (int col = 0; col < U.cols; ++col) {
      const double u = U.at<double>(row, col), v = V.at<double>(row, col);
      const bool has_u = std::isfinite(u), has_v = std::isfinite(v);
      if (!has_u && !has_v) continue;
      ScanCorrespondence c;
      c.cam_col = col, c.cam_row = row;
      c.u = has_u ? u : kNaN, c.v = has_v ? v : kNaN;
      c.confidence = r.decoded.confidence.at<double>(row, col);
      const Vec2<double> px(col + 0.5, row + 0.5);
      Triangulation<double> t;
      if (has_u && has_v)
        t = triangulate_rays(system.model_camera, system.model_projector, px, Vec2<double>(u, v));
      else if (has_u)
        t = triangulate_column(system.model_camera, system.model_projector, px, u);
      else
        t = triangulate_row(system.model_camera, system.model_projector, px, v);
      // One coded axis carries the depth alone: refuse it where a projector pixel of decoding
      // error moves the point by more than the scan allows (a ray grazing the plane).
      if (t.ok() && !(has_u && has_v) &&
          !(std::abs(t.depth_per_pixel) <= system.scenario.scan.max_depth_per_pixel)) {
        t.status = TriangulationStatus::kParallel;
        ++s.ill_conditioned;
      }
      c.triangulated = t.ok();
      if (c.triangulated) c.point = t.point;
      c.true_u = c.true_v = kNaN;
      c.error_mm = kNaN;
      if (has_truth) {
        c.lit =
            r.truth.light.at<std::uint8_t>(row, col) == static_cast<std::uint8_t>(PixelLight::kLit);
        if (c.lit) {
          c.true_u = r.truth.u.at<double>(row, col);
          c.true_v = r.truth.v.at<double>(row, col);
        }
        c.wrong_code = !c.lit || (has_u && !(std::abs(u - c.true_u) <= traits.code_width_u)) ||
                       (has_v && !(std::abs(v - c.true_v) <= traits.code_width_v));
        if (c.wrong_code) ++s.wrong;
        if (c.lit && c.triangulated) {
          const cv::Vec3d X = r.truth.point.at<cv::Vec3d>(row, col);
          c.error_mm = 1000.0 * (c.point - Eigen::Vector3d(X[0], X[1], X[2])).norm();
          sum2_all += c.error_mm * c.error_mm, ++n_all;
          if (!c.wrong_code) errors.push_back(c.error_mm), sum2 += c.error_mm * c.error_mm;
        }
      }
      ++s.decoded;
      if (c.triangulated) ++s.points;
      r.correspondences.push_back(c);
    }
  }
  s.has_truth = has_truth;
  if (has_truth) {
    s.lit_pixels = r.truth.lit_pixels;
    s.coverage = s.lit_pixels > 0 ? double(s.points) / double(s.lit_pixels) : 0.0;
    s.wrong_codes = s.decoded > 0 ? double(s.wrong) / double(s.decoded) : 0.0;
    if (!errors.empty()) {
      s.rms_error_mm = std::sqrt(sum2 / double(errors.size()));
      s.max_error_mm = *std::max_element(errors.begin(), errors.end());
      std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
      s.median_error_mm = errors[errors.size() / 2];
    } else {
      s.rms_error_mm = s.max_error_mm = s.median_error_mm = kNaN;
    }
    s.rms_error_all_mm = n_all > 0 ? std::sqrt(sum2_all / double(n_all)) : kNaN;
  } else {
    s.coverage = s.wrong_codes = s.rms_error_mm = s.max_error_mm = s.median_error_mm =
        s.rms_error_all_mm = kNaN;
  }
}

// Runs f, rewriting the library's option names in its std::invalid_argument into the scenario's
// keys: the pattern options are the [scan] keys of the same names ("time.period" is
// scan.period), the decoders' calibration comes from scan.crosstalk and scan.gamma, the render
// options from [scan].
template <class F>
auto with_scan_keys(F&& f) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    std::string message = e.what();
    static const std::pair<const char*, const char*> kKeys[] = {
        {"pattern_render.projector_blur_sigma", "scan.projector_blur"},
        {"pattern_render.blur_sigma", "scan.camera_blur"},
        {"pattern_render.projector_gamma", "scan.gamma"},
        {"pattern_render: the projector does not see the surface",
         "projector: the projector does not light any part of the surface the camera sees "
         "(projector.position, projector.rotation_deg, task.initial_position)"},
        {"pattern_render.", "scan."}};
    for (const auto& [library, key] : kKeys)
      if (message.rfind(library, 0) == 0) {
        message = key + message.substr(std::string(library).size());
        break;
      }
    // Pattern options anywhere in the message: time.<name> and one_shot.<name> are scan.<name>,
    // the calibration is scan.crosstalk and scan.gamma.
    static const std::regex kCalibration(R"(\b(time\.projector_gamma|one_shot\.gamma)\b)");
    static const std::regex kOption(R"(\b(time|one_shot)\.([a-z_]+))");
    message = std::regex_replace(message, kCalibration, "scan.gamma");
    message = std::regex_replace(message, kOption, "scan.$2");
    throw std::invalid_argument(message);
  }
}

std::unique_ptr<Pattern> pattern_of_scan(PatternKind kind, const PatternOptions& options) {
  return with_scan_keys([&] { return make_pattern(kind, options); });
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Decodes r.frames, triangulates and judges, and fills the summary but its total time.
void decode_and_judge(const ScanSystem& system, ScanResult& r) {
  const Pattern& pattern = *system.code;
  const auto t0 = std::chrono::steady_clock::now();
  r.decoded = pattern.decode(r.frames);
  r.summary.decode_seconds = seconds_since(t0);
  triangulate_and_judge(system, pattern, r);
  r.summary.pattern = system.scenario.scan.pattern;
  r.summary.traits = pattern.traits();
  r.summary.frames = static_cast<int>(r.frames.size());
  r.summary.projector_width = system.pattern.width;
  r.summary.projector_height = system.pattern.height;
}

}  // namespace

Projector<double> projector_from(const ProjectorConfig& c) {
  Projector<double> p;
  p.lens.fx = c.fx, p.lens.fy = c.fy, p.lens.u0 = c.u0, p.lens.v0 = c.v0;
  p.lens.k1 = c.k1, p.lens.k2 = c.k2, p.lens.width = c.width, p.lens.height = c.height;
  p.camera_from_projector = pose_from_position_rotation_deg<double>(c.position, c.rotation_deg);
  return p;
}

Projector<double> true_projector_from(const ProjectorConfig& c, const ErrorsConfig& e) {
  Projector<double> p = projector_from(c);
  p.lens.fx *= e.projector_fx_scale, p.lens.fy *= e.projector_fy_scale;
  p.lens.u0 += e.projector_u0_offset, p.lens.v0 += e.projector_v0_offset;
  // Rotation about the projector centre, then translation, both in the camera frame.
  p.camera_from_projector.R = rotation_deg(e.projector_rotation_deg) * p.camera_from_projector.R;
  p.camera_from_projector.p += e.projector_translation;
  return p;
}

ScanSystem build_scan_system(const Scenario& scenario) {
  ScanSystem sys;
  sys.scenario = scenario;
  const ScanConfig& scan = scenario.scan;
  sys.model_camera = camera_from(scenario.camera);
  sys.model_projector = projector_from(scenario.projector);
  sys.truth.camera = true_camera_from(scenario.camera, scenario.errors);
  sys.truth.projector = true_projector_from(scenario.projector, scenario.errors);
  sys.truth.world_from_camera = pose_from_position_rotation_deg<double>(
      scenario.task.initial_position, scenario.task.initial_rotation_deg);
  sys.truth.surface_world = surface_from(scenario.surface);

  sys.pattern.width = scenario.projector.width;
  sys.pattern.height = scenario.projector.height;
  sys.pattern.axes = scan.axes;
  sys.pattern.time = scan.time;
  sys.pattern.one_shot = scan.one_shot;
  // The decoders' radiometric calibration is the radiometry the scene renders with (a calibrated
  // projector-camera pair); the direct codes take one gamma, the channels' mean.
  for (int i = 0; i < 9; ++i) sys.pattern.time.crosstalk[i] = scan.crosstalk(i / 3, i % 3);
  for (int i = 0; i < 3; ++i) sys.pattern.time.projector_gamma[i] = scan.gamma(i);
  sys.pattern.one_shot.gamma = scan.gamma.mean();

  PatternRenderOptions& ro = sys.render;
  ro.supersampling = scan.supersampling;
  ro.colour_camera = scan.camera == ScanCamera::kColour;
  ro.reflectance = scan.reflectance;
  if (scan.albedo == AlbedoMap::kChecker) {
    // scan.reflectance is checked with the render options; the second colour only enters the
    // 8-bit texture, which would clip it.
    check_reflectance("scan.checker_reflectance", scan.checker_reflectance);
    ro.texture = checker_texture(scan.reflectance, scan.checker_reflectance);
    ro.texture_scale = scan.checker_size / 32.0;
  }
  ro.projector_gamma = scan.gamma;
  ro.projector_gain = Eigen::Vector3d::Constant(scan.projector_gain / 255.0);
  ro.projector_blur_sigma = scan.projector_blur;
  ro.crosstalk = scan.crosstalk;
  ro.ambient = scan.ambient;
  ro.blur_sigma = scan.camera_blur;
  ro.read_noise = scan.read_noise;
  ro.electrons_per_grey = scan.electrons_per_grey;
  ro.seed = static_cast<std::uint64_t>(scan.seed);
  ro.reference_distance = reference_distance(sys.truth);
  with_scan_keys([&] { validate_pattern_render_options(ro); });

  sys.code = pattern_of_scan(scan.pattern, sys.pattern);
  if (sys.code->traits().colour && scan.camera == ScanCamera::kGrey)
    throw std::invalid_argument(std::string("scan.camera: pattern \"") + to_string(scan.pattern) +
                                "\" is a colour pattern and needs camera = \"colour\"");
  return sys;
}

ScanResult run_scan(const ScanSystem& system) {
  const auto t0 = std::chrono::steady_clock::now();
  ScanResult r;
  r.patterns = system.code->generate();
  const PatternRenderer renderer =
      with_scan_keys([&] { return PatternRenderer(system.truth, system.render); });
  r.frames = renderer.render(r.patterns);
  r.truth = renderer.truth();
  decode_and_judge(system, r);
  r.summary.seconds = seconds_since(t0);
  return r;
}

ScanResult decode_frames(const ScanSystem& system, std::vector<cv::Mat> frames) {
  const auto t0 = std::chrono::steady_clock::now();
  ScanResult r;
  for (const cv::Mat& f : frames)
    if (!f.empty() && (f.cols != system.model_camera.width || f.rows != system.model_camera.height))
      throw std::invalid_argument("frames: " + std::to_string(f.cols) + "x" +
                                  std::to_string(f.rows) + " frames, the camera is " +
                                  std::to_string(system.model_camera.width) + "x" +
                                  std::to_string(system.model_camera.height));
  r.frames = std::move(frames);
  decode_and_judge(system, r);
  r.summary.seconds = seconds_since(t0);
  return r;
}

}  // namespace slvs::inline coded
