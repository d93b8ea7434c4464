// Closed loop on images (docs/images.md): the discrete-time loop of simulate() (zero-order hold at
// the scenario's period, pose update T_{k+1} = T_k exp(T v)) where the controller's measurement
// comes from spots DETECTED in rendered frames instead of the exact pixels.
//
// Each period k (t = k T): render the frame at the true pose (true camera, true sensor, surface;
// render.hpp), optionally disturb it, detect and associate the spots with the controller's model
// (detect.hpp; with tracking, each laser only looks within track_radius of its previous spot and
// is not re-acquired elsewhere), convert the detected pixels through the model camera and compute
// s, e, L_hat and v exactly as the analytic loop does (evaluate_from_pixels), then move the camera
// by the applied screw.
//
// Stop reasons: "converged" (|e| < tolerance), "time_limit", "detection_failed" (a laser missing,
// ambiguous, cut by the border, or saturated unless accepted: the detail names the laser and why,
// with the true status of its spot), "spot_lost" (the true spots are lost although detection
// succeeded), "lhat_singular", "diverged". A detection failure always stops the loop: the
// controller never runs on an association the detector could not make unambiguously.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>

#include <slvs/servo/simulate.hpp>
#include <slvs/vision/detect.hpp>
#include <slvs/vision/render.hpp>

namespace slvs::inline vision {

struct ImageLoopSample {
  double t = 0.0;
  long frame = 0;
  Pose<double> pose;       // true pose when the frame was taken
  Evaluation evaluation;   // from the detected pixels (valid: detection usable and spots true)
  Eigen::VectorXd s_true;  // features from the exact pixels at this pose (analytic measurement)
  DetectionResult detection;
  std::vector<SpotTruth> truth;
  std::vector<double> spot_error;  // |detected - true| px per laser; NaN without a pixel
  double render_ms = 0.0, detect_ms = 0.0;
};

struct ImageLoopOptions {
  RenderOptions render;
  DetectorOptions detector;
  bool tracking = true;
  bool accept_saturated = false;  // run on saturated spots (their position may be biased)
  double tolerance = 0.0;         // converged when |e| < tolerance; 0: simulation.tolerance
  bool record_samples = true;     // keep every sample (the last one is always kept)
  // Called on each rendered frame before detection (e.g. to add a stray blob in a test).
  std::function<void(long frame, cv::Mat& image)> disturb;
  // Called on each frame after detection, with the (disturbed) image.
  std::function<void(const ImageLoopSample& sample, const cv::Mat& image)> on_frame;
  // Non-empty: writes frame_<k>.png (5 digits) there every frame_stride frames (created if
  // needed; failures throw OutputError).
  std::filesystem::path frame_directory;
  int frame_stride = 1;
};

struct ImageLoopResult {
  std::vector<ImageLoopSample> samples;
  SimulationSummary summary;  // reasons above; steps = periods
  long frames = 0;
  // Diagnostics against the ground truth (the controller never sees it):
  long wrong_associations = 0;  // "ok" detections farther than 3 px from their true spot, or
                                // of a spot that is not in the image
  double spot_error_rms = 0.0;  // over the "ok" detections of all frames, px (NaN if none)
  double spot_error_max = 0.0;
  long spot_errors = 0;                     // their number
  double render_ms = 0.0, detect_ms = 0.0;  // mean per frame
};

// From the scenario's initial pose (or `initial`), at the scenario's period, until t_final or
// max_steps. Laser tasks only (throws ServoError otherwise); throws std::invalid_argument for bad
// options.
ImageLoopResult simulate_image_loop(const ServoSystem& system, const ImageLoopOptions& options = {},
                                    const std::optional<Pose<double>>& initial = std::nullopt);

}  // namespace slvs::inline vision
