#include <slvs/vision/image_loop.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include <slvs/io/output_files.hpp>

namespace slvs::inline vision {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kWrongAssociationPx = 3.0;

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// "laser 2 missing: ... (true spot 2: outside_image)".
std::string failure_detail(const DetectionResult& d, const std::vector<SpotTruth>& truth,
                           bool accept_saturated) {
  std::string detail = d.failure(accept_saturated);
  for (std::size_t k = 0; k < d.lasers.size() && k < truth.size(); ++k) {
    const auto s = d.lasers[k].status;
    if (s == DetectionStatus::kOk || (accept_saturated && s == DetectionStatus::kSaturated))
      continue;
    const SpotTruth& t = truth[k];
    detail += std::string(" (true spot ") + std::to_string(k + 1) + ": " +
              (t.occluded ? "occluded" : to_string(t.status)) + ")";
    break;
  }
  return detail;
}

}  // namespace

ImageLoopResult simulate_image_loop(const ServoSystem& sys, const ImageLoopOptions& options,
                                    const std::optional<Pose<double>>& initial) {
  if (sys.object_task)
    throw ServoError(
        "task.features: the image loop needs laser features (object_points has no "
        "laser spots)");
  if (options.frame_stride < 1)
    throw std::invalid_argument("image loop: frame_stride must be >= 1");
  const SimulationConfig& cfg = sys.scenario.simulation;
  const double tolerance = options.tolerance > 0.0 ? options.tolerance : cfg.tolerance;
  const Renderer renderer(sys.true_camera, options.render);
  SpotDetector detector(sys.model_camera, sys.model_sensor, options.detector);
  if (!options.frame_directory.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(options.frame_directory, ec);
    if (ec)
      throw OutputError("image loop: cannot create '" + options.frame_directory.string() +
                        "': " + ec.message());
  }

  Pose<double> pose = initial.value_or(pose_from_position_rotation_deg<double>(
      sys.scenario.task.initial_position, sys.scenario.task.initial_rotation_deg));
  ImageLoopResult result;
  std::optional<DetectionResult> previous;
  double se = 0.0, render_total = 0.0, detect_total = 0.0;
  result.spot_error_max = 0.0;
  ImageLoopSample last;
  StopReason reason = StopReason::kNone;
  std::string detail;
  long k = 0;
  for (;; ++k) {
    ImageLoopSample s;
    s.t = double(k) * cfg.period;
    s.frame = k;
    s.pose = pose;
    auto t0 = std::chrono::steady_clock::now();
    RenderedFrame frame =
        renderer.render(pose, sys.surface_world, sys.true_sensor, static_cast<std::uint64_t>(k));
    s.render_ms = ms_since(t0);
    if (options.disturb) options.disturb(k, frame.image);
    t0 = std::chrono::steady_clock::now();
    s.detection = detector.detect(frame.image, options.tracking && previous ? &*previous : nullptr,
                                  /*reacquire=*/false);
    s.detect_ms = ms_since(t0);
    s.truth = frame.truth;
    render_total += s.render_ms;
    detect_total += s.detect_ms;

    // Ground-truth diagnostics.
    s.spot_error.assign(s.detection.lasers.size(), kNaN);
    for (std::size_t q = 0; q < s.detection.lasers.size(); ++q) {
      const LaserDetection& d = s.detection.lasers[q];
      if (!d.pixel || q >= s.truth.size()) continue;
      const SpotTruth& t = s.truth[q];
      if (!t.drawn) {
        if (d.status == DetectionStatus::kOk) ++result.wrong_associations;
        continue;
      }
      s.spot_error[q] = (*d.pixel - t.pixel).norm();
      if (d.status != DetectionStatus::kOk) continue;
      if (s.spot_error[q] > kWrongAssociationPx) ++result.wrong_associations;
      se += s.spot_error[q] * s.spot_error[q];
      ++result.spot_errors;
      result.spot_error_max = std::max(result.spot_error_max, s.spot_error[q]);
    }

    const Surface<double> surface_c = pulled_back(sys.surface_world, pose);
    const Evaluation reference = evaluate_pose(sys, pose);
    if (reference.valid) s.s_true = reference.s;
    if (!s.detection.usable(options.accept_saturated)) {
      reason = StopReason::kDetectionFailed;
      detail = failure_detail(s.detection, s.truth, options.accept_saturated);
      s.evaluation = reference;  // truth fields only: no measurement, no control
      s.evaluation.valid = false;
      s.evaluation.invalid_reason = detail;
      s.evaluation.s.resize(0);
      s.evaluation.e.resize(0);
      s.evaluation.v_command.setZero();
      s.evaluation.v_applied.setZero();
    } else {
      std::vector<Eigen::Vector2d> pixels;
      for (const auto& d : s.detection.lasers) pixels.push_back(*d.pixel);
      s.evaluation = evaluate_from_pixels(sys, pixels, surface_c);
      const Evaluation& ev = s.evaluation;
      if (!ev.valid) {
        reason = StopReason::kSpotLost;
        detail = ev.invalid_reason;
      } else if (!ev.v_applied.allFinite()) {
        reason = StopReason::kDiverged;
      } else if (ev.e.norm() < tolerance) {
        reason = StopReason::kConverged;
      } else if (ev.lhat_conditioning < sys.scenario.controller.singular_threshold) {
        reason = StopReason::kLhatSingular;
      }
    }
    if (options.on_frame) options.on_frame(s, frame.image);
    if (!options.frame_directory.empty() && k % options.frame_stride == 0) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05ld.png", k);
      const std::filesystem::path path = options.frame_directory / name;
      if (!cv::imwrite(path.string(), frame.image))
        throw OutputError("image loop: cannot write '" + path.string() + "'");
    }
    if (reason == StopReason::kNone && (s.t + 0.5 * cfg.period > cfg.t_final || k >= cfg.max_steps))
      reason = StopReason::kTimeLimit;
    const Vec6<double> v = s.evaluation.v_applied;
    last = s;
    if (options.record_samples) result.samples.push_back(std::move(s));
    if (reason != StopReason::kNone) break;
    previous = last.detection;
    pose = pose * se3_exp<double>(Vec6<double>(v * cfg.period));
  }
  if (!options.record_samples) result.samples.push_back(last);

  result.frames = k + 1;
  result.spot_error_rms =
      result.spot_errors > 0 ? std::sqrt(se / double(result.spot_errors)) : kNaN;
  if (result.spot_errors == 0) result.spot_error_max = kNaN;
  result.render_ms = render_total / double(result.frames);
  result.detect_ms = detect_total / double(result.frames);
  SimulationSummary& sum = result.summary;
  sum.reason = reason;
  sum.detail = detail;
  sum.converged = reason == StopReason::kConverged;
  sum.t_final = last.t;
  sum.steps = k;
  sum.final_error_norm = last.evaluation.valid ? last.evaluation.e.norm() : kNaN;
  double tilt = kNaN, depth = kNaN;
  axis_tilt_and_depth(pulled_back(sys.surface_world, last.pose), tilt, depth);
  sum.final_tilt_deg = tilt;
  sum.final_depth = depth;
  sum.final_position = last.pose.p;
  sum.final_rotation_deg = Eigen::Vector3d(so3_log<double>(last.pose.R) / kDegToRad);
  return result;
}

}  // namespace slvs::inline vision
