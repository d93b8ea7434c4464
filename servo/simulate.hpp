// Closed-loop simulation of a servo system.
//
// Plants:
//   full pose    state (p, q): world-from-camera position and unit quaternion (w, x, y, z);
//                dp/dt = R V, dq/dt = q * (0, W) / 2  (=> dR/dt = R [W]x), (V, W) the applied
//                screw.
//   planar       state (alpha, beta, gamma): the true plane Z = alpha X + beta Y + gamma in the
//                camera frame, d/dt = L_abg(state) v (docs/math.md section 8). Laser tasks on a
//                plane only; it ignores where on the plane the camera is.
// Modes:
//   continuous   CVODE (Adams, dense Newton) with events: converged (|s - s*| = tolerance),
//                spot lost (validity margin = 0), L_hat singular (conditioning = threshold);
//                samples every `period` seconds and at the stop.
//   discrete     zero-order hold: v computed from the measurement at t_k, held for `period`;
//                pose update T_{k+1} = T_k exp(period * v) (SE(3) exponential; planar: the plane
//                is moved by the same exact rigid motion).
// Stop reasons (StopReason; names as written in outputs): converged, spot_lost, lhat_singular,
// time_limit, integration_failure, diverged (non-finite control); the image loop adds
// detection_failed.
#pragma once

#include <slvs/model/enum_names.hpp>

#include <functional>
#include <optional>

#include <slvs/servo/servo_system.hpp>

namespace slvs::inline servo {

// Why a run stopped. kNone: it has not (a default summary).
enum class StopReason {
  kNone,
  kConverged,
  kSpotLost,
  kLhatSingular,
  kTimeLimit,
  kIntegrationFailure,
  kDiverged,
  kDetectionFailed,
};

// "converged", "spot_lost", ... ("" for kNone), as in summary.json and the CSV outputs.
constexpr auto names_of(StopReason) {
  return names_in_order<StopReason>({"", "converged", "spot_lost", "lhat_singular", "time_limit",
                                     "integration_failure", "diverged", "detection_failed"});
}

struct SimulationSample {
  double t = 0.0;
  Pose<double> pose;         // full-pose plant
  PlaneDepth<double> plane;  // true plane in the camera frame (planar surfaces)
  Evaluation evaluation;
};

struct SimulationSummary {
  bool converged = false;
  StopReason reason = StopReason::kNone;
  std::string detail;  // e.g. "spot 2 outside_image" or the integrator's message
  double t_final = 0.0;
  double final_error_norm = 0.0;
  std::optional<Eigen::Vector3d> final_position;      // full-pose plant only
  std::optional<Eigen::Vector3d> final_rotation_deg;  // rotation vector, degrees
  double final_tilt_deg = 0.0;
  double final_depth = 0.0;
  long steps = 0;  // CVODE internal steps, or periods
};

struct SimulationResult {
  std::vector<SimulationSample> samples;
  SimulationSummary summary;
};

enum class PlantKind { kFullPose, kPlanar };
constexpr auto names_of(PlantKind) {
  return names_in_order<PlantKind>({"full_pose", "planar"});
}

struct SimulationOptions {
  PlantKind plant = PlantKind::kFullPose;
  bool record_samples = true;
};

// Simulates from the scenario's initial pose (or `initial` when given) with the scenario's
// [simulation] settings.
SimulationResult simulate(const ServoSystem& system, const SimulationOptions& options = {},
                          const std::optional<Pose<double>>& initial = std::nullopt);

}  // namespace slvs::inline servo
