// A servo system built from a scenario: the truth (true camera, true sensor, surface, hand-eye
// rotation) kept apart from the controller's belief (nominal camera and sensor, feature set,
// desired features s*, L*). The controller only ever sees pixels made by the truth.
//
// Frames: surface and object points in the world frame; camera poses world-from-camera; spots,
// screws and interaction matrices in the camera frame. Units: metres, radians inside, pixels.
#pragma once

#include <stdexcept>
#include <string>

#include <slvs/model/control_law.hpp>
#include <slvs/model/gain_schedule.hpp>
#include <slvs/model/interaction.hpp>
#include <slvs/scenario/scenario.hpp>

namespace slvs::inline servo {

// A scenario that parses but cannot be run (incompatible choices, spots lost at the start...).
// The message starts with the scenario key or the cause.
class ServoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ServoSystem {
  Scenario scenario;
  bool object_task = false;  // object_points: world points instead of laser spots
  bool plane_dof_only = true;

  // Truth.
  PinholeCamera<double> true_camera;
  LaserSensor<double> true_sensor;
  Surface<double> surface_world;
  bool surface_is_plane = true;
  Eigen::Matrix3d hand_eye = Eigen::Matrix3d::Identity();  // applied screw = (R V, R W)
  std::vector<Eigen::Vector3d> object_points_world;

  // Belief.
  PinholeCamera<double> model_camera;
  LaserSensor<double> model_sensor;
  LaserFeatureSet features;  // laser tasks
  Pose<double> desired_pose;
  ImagePoints<double> desired_points;  // image points behind s* (measured or modelled)
  std::vector<double> desired_depths;  // object_points: depth of each point at the desired pose
  Eigen::VectorXd s_star;
  MatX6<double> L_star;  // L_hat at the desired features
  int L_star_rank = 0;   // rank of L* on the controlled DOF
  std::vector<std::string> feature_names;
};

// The nominal camera of [camera] (pixels, distortion as given).
PinholeCamera<double> camera_from(const CameraConfig& camera);

// The true camera: [camera] with the camera entries of [errors] (true fx = fx_scale * fx, true
// u0 = u0 + u0_offset, the same for y; distortion as nominal).
PinholeCamera<double> true_camera_from(const CameraConfig& camera, const ErrorsConfig& errors);

// The surface of [surface], in the world frame.
Surface<double> surface_from(const SurfaceConfig& surface);

// Validates the scenario's combination of choices and precomputes s*, L*. Throws ServoError.
ServoSystem build_servo_system(const Scenario& scenario);

// The controller's gain schedule (model/gain_schedule.hpp) of a scenario's [controller].
inline GainSchedule gain_schedule(const ControllerConfig& c) {
  return {c.gain, c.gain_at_zero, c.gain_slope_at_zero};
}

// Everything the loop needs at one configuration.
struct Evaluation {
  bool valid = false;          // every spot/point visible
  std::string invalid_reason;  // e.g. "spot 2 outside_image"
  std::vector<Eigen::Vector2d> pixels;
  std::vector<SpotStatus> statuses;
  Eigen::VectorXd s, e;    // features and error s - s*
  MatX6<double> L, L_hat;  // true interaction matrix; the one the controller uses
  Vec6<double> v_command = Vec6<double>::Zero();  // controller output (camera frame it believes)
  Vec6<double> v_applied = Vec6<double>::Zero();  // what moves the camera (hand-eye applied)
  double gain = 0.0;
  double lhat_conditioning = 0.0;  // sigma_r / sigma_1 of the used L on the controlled DOF
  double validity_margin = 0.0;    // > 0 while every spot is valid (pixels to border, mm depth)
  int margin_index = -1;           // the spot (or point) with the smallest margin
  double tilt_deg = 0.0;           // optical axis vs surface normal where the axis meets it
  double depth = 0.0;              // along the optical axis to the surface (NaN if it misses)
};

// What a spot just past the image border means for an evaluation.
//   kHard      it is lost: valid = false, no control (what the robot would see).
//   kExtended  laser tasks only: when every lost spot is merely outside the image, the control
//              is still computed from its (geometrically continued) pixel and valid = true,
//              while validity_margin < 0 and invalid_reason say it is out. An integrator's
//              right-hand side uses it, so that a step slightly past the border is defined and
//              the spot-lost event (margin = 0) is located by the root finder instead of the
//              step failing.
enum class ImageBorder { kHard, kExtended };

// Full pose (world-from-camera).
Evaluation evaluate_pose(const ServoSystem& system, const Pose<double>& pose,
                         ImageBorder border = ImageBorder::kHard);
// Laser tasks, measured pixels given (e.g. detected in an image): s, e, L_hat and the control come
// from `pixels` (one per laser, in laser order); the truth fields (statuses, validity, true L,
// tilt, depth) from the true spots on the surface (camera frame); `pixels` holds the given ones.
Evaluation evaluate_from_pixels(const ServoSystem& system,
                                const std::vector<Eigen::Vector2d>& pixels,
                                const Surface<double>& surface_in_camera);
// Reduced planar model: the true plane in the camera frame (laser tasks, planar surface only).
Evaluation evaluate_plane(const ServoSystem& system, const PlaneDepth<double>& plane,
                          ImageBorder border = ImageBorder::kHard);

// The true plane in the camera frame at a pose (planar surface only).
PlaneDepth<double> plane_in_camera(const ServoSystem& system, const Pose<double>& pose);

// A camera pose (world-from-camera) at which the true plane in the camera frame is
// x = (alpha, beta, gamma): the desired pose rotated by the smallest rotation taking the plane's
// normal to the desired one, and translated along the world normal. Throws ServoError when
// plane_in_camera does not give x back (to 1e-9).
Pose<double> pose_for_plane(const ServoSystem& system, const Eigen::Vector3d& x);

// Tilt (deg) and depth of the surface along the optical axis; NaN when the axis misses.
void axis_tilt_and_depth(const Surface<double>& surface_in_camera, double& tilt_deg, double& depth);

}  // namespace slvs::inline servo
