// Scenario: everything a closed-loop study needs, as plain data (double precision).
//
// A scenario separates the controller's *belief* (nominal camera, nominal sensor, feature set,
// control law) from the *truth* (nominal + [errors]). All lengths are in metres, angles in the
// units their names say (`_deg` = degrees), pixels in pixels. Poses are world-from-camera:
// a camera-frame point P_c maps to the world as R * P_c + position, with R built from a
// rotation vector given in degrees (axis * angle).
//
// Parsing (TOML) lives in scenario_toml.hpp; this header is I/O free.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include <slvs/model/enum_names.hpp>
#include <slvs/scenario/scan_options.hpp>

namespace slvs::inline scenario {

// Nominal pinhole camera: what the controller believes. Pixels u = u0 + fx * x_d, v = v0 + fy * y_d
// with x_d = x (1 + k1 r^2 + k2 r^4), r^2 = x^2 + y^2, (x, y) the normalised point.
struct CameraConfig {
  int width = 640;
  int height = 480;
  double fx = 800.0;
  double fy = 800.0;
  double u0 = 320.0;
  double v0 = 240.0;
  double k1 = 0.0;
  double k2 = 0.0;
};

// One laser in the camera frame: ray origin + mu * direction, mu > 0. direction need not be unit
// in the file; it is normalised on load.
struct LaserConfig {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
};

enum class SensorLayout { kCross, kExplicit };
constexpr auto names_of(SensorLayout) {
  return names_in_order<SensorLayout>({"cross", "explicit"});
}

// Nominal sensor. Cross: four lasers parallel to the optical axis with origins (L,0,0), (0,L,0),
// (-L,0,0), (0,-L,0), L = half_width. Explicit: the listed lasers (at least 3).
struct SensorConfig {
  SensorLayout layout = SensorLayout::kCross;
  double half_width = 0.1;
  std::vector<LaserConfig> lasers;  // explicit layout only
};

enum class SurfaceType { kPlane, kSphere, kEllipticCylinder, kHyperbolicCylinder, kQuadric };
constexpr auto names_of(SurfaceType) {
  return names_in_order<SurfaceType>(
      {"plane", "sphere", "elliptic_cylinder", "hyperbolic_cylinder", "quadric"});
}

// Surface in the world frame.
//  plane:               normal . (P - point) = 0                       (default z_w = 0)
//  sphere:              |P - center| = radius
//  elliptic_cylinder:   (x/a)^2 + (y/b)^2 = 1 in the local frame (x along major_direction,
//                       z along axis, origin at center), radii = (a, b)
//  hyperbolic_cylinder: (x/a)^2 - (y/b)^2 = 1 in the same local frame
//  quadric:             P' Q P + 2 q' P + q0 = 0 (Q symmetric)
struct SurfaceConfig {
  SurfaceType type = SurfaceType::kPlane;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();           // plane
  Eigen::Vector3d point = Eigen::Vector3d::Zero();             // plane
  Eigen::Vector3d center = Eigen::Vector3d::Zero();            // sphere, cylinders
  double radius = 1.0;                                         // sphere
  Eigen::Vector3d axis = Eigen::Vector3d::UnitY();             // cylinders
  Eigen::Vector3d major_direction = Eigen::Vector3d::UnitX();  // cylinders
  Eigen::Vector2d radii = Eigen::Vector2d(1.0, 1.0);           // cylinders (a, b)
  Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();                 // quadric
  Eigen::Vector3d q = Eigen::Vector3d::Zero();                 // quadric
  double q0 = 0.0;                                             // quadric
};

enum class FeatureSetKind {
  kPlane3d,
  kPoints,
  kPointsCombination,
  kAreaAngles,
  kDecoupled,
  kRobust,
  kObjectPoints
};
constexpr auto names_of(FeatureSetKind) {
  return names_in_order<FeatureSetKind>({"plane3d", "points", "points_combination", "area_angles",
                                         "decoupled", "robust", "object_points"});
}

enum class DesiredSource { kTaught, kModel };
constexpr auto names_of(DesiredSource) {
  return names_in_order<DesiredSource>({"taught", "model"});
}

// points set: both image coordinates of every spot (2N) or the coordinate along each nominal
// epipolar line (N).
enum class PointCoordinates { kXY, kEpipolar };
constexpr auto names_of(PointCoordinates) {
  return names_in_order<PointCoordinates>({"xy", "epipolar"});
}

// object_points: the depth used in L_hat.
enum class DepthChoice { kTrue, kDesired, kConstant };
constexpr auto names_of(DepthChoice) {
  return names_in_order<DepthChoice>({"true", "desired", "constant"});
}

struct TaskConfig {
  FeatureSetKind features = FeatureSetKind::kDecoupled;
  double desired_depth = 0.6;
  DesiredSource desired = DesiredSource::kTaught;
  Eigen::Vector3d initial_position = Eigen::Vector3d(0.0, 0.0, -1.0);
  Eigen::Vector3d initial_rotation_deg = Eigen::Vector3d::Zero();
  PointCoordinates point_coordinates = PointCoordinates::kXY;
  // Desired pose (world-from-camera). Laser tasks: if absent, the camera faces the surface
  // along its normal at desired_depth, at the point where the initial optical axis meets it.
  std::optional<Eigen::Vector3d> desired_position;
  std::optional<Eigen::Vector3d> desired_rotation_deg;
  // object_points only.
  std::vector<Eigen::Vector3d> points;  // world frame
  DepthChoice depth = DepthChoice::kTrue;
  double depth_value = 0.0;  // when depth == kConstant
};

enum class InteractionChoice { kCurrent, kDesired, kMean };
constexpr auto names_of(InteractionChoice) {
  return names_in_order<InteractionChoice>({"current", "desired", "mean"});
}

enum class ControlledDof { kPlane, kAll };  // plane: (Vz, Wx, Wy); all: (V, W)
constexpr auto names_of(ControlledDof) {
  return names_in_order<ControlledDof>({"plane", "all"});
}

// v = -lambda L_hat^+ (s - s*). Adaptive gain (when gain_at_zero > 0):
//   lambda(|e|) = (l0 - linf) exp(-slope |e| / (l0 - linf)) + linf, l0 = gain_at_zero,
//   linf = gain, slope = gain_slope_at_zero. Saturation scales the whole screw so that
//   |V| <= max_linear_speed and |W| <= max_angular_speed (0 = no limit).
struct ControllerConfig {
  double gain = 1.0;
  InteractionChoice interaction = InteractionChoice::kDesired;
  ControlledDof dof = ControlledDof::kPlane;
  double gain_at_zero = 0.0;
  double gain_slope_at_zero = 0.0;
  double max_linear_speed = 0.0;   // m/s
  double max_angular_speed = 0.0;  // rad/s
  // L_hat is declared singular when its r-th singular value over the first drops below this,
  // r being its rank at the desired pose.
  double singular_threshold = 1e-6;
};

// Per-laser rigid error, applied about the laser's own origin, after the sensor misalignment.
struct LaserErrorConfig {
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

// Truth minus belief.
//  sensor: true laser k = (R_m O_k + t_m, R_m u_k), R_m from sensor_rotation_deg.
//  camera: true fx = fx_scale * fx, true u0 = u0 + u0_offset (same for y); distortion as nominal.
//  hand-eye: the robot applies the commanded screw (V, W) as (R_he V, R_he W) in the camera.
struct ErrorsConfig {
  Eigen::Vector3d sensor_rotation_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d sensor_translation = Eigen::Vector3d::Zero();
  std::vector<LaserErrorConfig> lasers;  // empty, or one per laser
  double fx_scale = 1.0;
  double fy_scale = 1.0;
  double u0_offset = 0.0;
  double v0_offset = 0.0;
  Eigen::Vector3d hand_eye_rotation_deg = Eigen::Vector3d::Zero();
  // Projector: true fx = projector_fx_scale * fx, true u0 = u0 + projector_u0_offset (same for
  // y); true pose = nominal pose composed with the rigid error (rotation, then translation, in
  // the camera frame).
  double projector_fx_scale = 1.0;
  double projector_fy_scale = 1.0;
  double projector_u0_offset = 0.0;
  double projector_v0_offset = 0.0;
  Eigen::Vector3d projector_rotation_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d projector_translation = Eigen::Vector3d::Zero();
};

enum class SimulationMode { kContinuous, kDiscrete };
constexpr auto names_of(SimulationMode) {
  return names_in_order<SimulationMode>({"continuous", "discrete"});
}

struct SimulationConfig {
  SimulationMode mode = SimulationMode::kContinuous;
  double t_final = 10.0;    // s
  double period = 0.04;     // s, discrete mode (and output sampling in continuous mode)
  double rtol = 1e-8;       // CVODE
  double atol = 1e-10;      // CVODE
  double tolerance = 1e-6;  // converged when |s - s*| < tolerance
  long max_steps = 100000;  // CVODE internal steps / discrete periods
  double max_step = 0.0;    // s, CVODE's largest step (continuous mode); 0: no limit
};

// ---- Coded structured light: the projector and the scan ([projector], [scan]) ----------------

// A pattern of coded structured light (coded/pattern.hpp, docs/coded_light.md).
enum class PatternKind {
  kBinary,           // Posdamer-Altschuler binary stripes
  kGray,             // Inokuchi Gray code
  kNaryGray,         // Caspi: n-ary Gray code in colour
  kGrayPhaseShift,   // Gray code + N-step phase shifting
  kLineShift,        // Guhring: Gray code + shifted lines
  kOpencvGray,       // OpenCV structured_light::GrayCodePattern, then white, then black
  kDebruijnStripes,  // Zhang-Curless-Seitz De Bruijn colour stripes, DP decoding along scanlines
  kMarray,           // pseudo-random M-array of coloured spots, window decoding
  kGreyRamp,         // Carrihill-Hummel intensity ratio
  kRainbow,          // Tajima-Iwakawa rainbow (hue ramp)
  kPagesDebruijn,    // the thesis' De Bruijn stripes with both peaks and edges located
};
constexpr auto names_of(PatternKind) {
  return names_in_order<PatternKind>({"binary", "gray", "nary_gray", "gray_phase_shift",
                                      "line_shift", "opencv_gray", "debruijn_stripes", "marray",
                                      "grey_ramp", "rainbow", "pages_debruijn"});
}

// Which projector axes a pattern codes: columns (u_p: plane triangulation), rows (v_p), or both
// (ray triangulation).
enum class CodedAxes { kColumns, kRows, kBoth };
constexpr auto names_of(CodedAxes) {
  return names_in_order<CodedAxes>({"columns", "rows", "both"});
}

// The nominal projector: an inverse pinhole (same pixel convention as the camera: pixel (i, j)
// covers [i, i + 1) x [j, j + 1)), rigidly mounted on the camera: a projector-frame point X_p is
// X_c = R X_p + position in the camera frame, R from rotation_deg (rotation vector).
struct ProjectorConfig {
  int width = 1024;
  int height = 768;
  double fx = 1400.0;
  double fy = 1400.0;
  double u0 = 512.0;
  double v0 = 384.0;
  double k1 = 0.0;
  double k2 = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d(0.2, 0.0, 0.0);
  Eigen::Vector3d rotation_deg = Eigen::Vector3d(0.0, -14.0, 0.0);
};

enum class ScanCamera { kColour, kGrey };
constexpr auto names_of(ScanCamera) {
  return names_in_order<ScanCamera>({"colour", "grey"});
}

enum class AlbedoMap { kUniform, kChecker };
constexpr auto names_of(AlbedoMap) {
  return names_in_order<AlbedoMap>({"uniform", "checker"});
}

// A scan: the pattern, and the radiometry of the survey's model C = A K P(c) + C0 per camera pixel
// (A crosstalk, K per-channel reflectance, P the projector's response c -> gain (c/255)^gamma,
// C0 ambient), blur, noise and 8-bit quantisation (coded/pattern_render.hpp).
struct ScanConfig {
  PatternKind pattern = PatternKind::kGray;
  CodedAxes axes = CodedAxes::kColumns;
  ScanCamera camera = ScanCamera::kColour;
  int supersampling = 2;
  Eigen::Matrix3d crosstalk = Eigen::Matrix3d::Identity();
  Eigen::Vector3d reflectance = Eigen::Vector3d(0.8, 0.8, 0.8);
  AlbedoMap albedo = AlbedoMap::kUniform;
  Eigen::Vector3d checker_reflectance = Eigen::Vector3d(0.8, 0.35, 0.2);
  double checker_size = 0.05;
  Eigen::Vector3d gamma = Eigen::Vector3d(1.0, 1.0, 1.0);
  double projector_gain = 220.0;
  Eigen::Vector3d ambient = Eigen::Vector3d(8.0, 8.0, 8.0);
  double projector_blur = 0.5;
  double camera_blur = 0.5;
  double read_noise = 1.0;
  double electrons_per_grey = 40.0;
  long seed = 1;
  // Plane triangulation: a point whose first-order depth error per projector pixel exceeds this
  // (m / px) is not triangulated (the camera ray grazes the projector's plane).
  double max_depth_per_pixel = 0.05;
  // The patterns' own options (scenario/scan_options.hpp), keys of [scan] of the same names.
  TimeCodeOptions time;
  OneShotOptions one_shot;
};

struct Scenario {
  std::string name = "scenario";
  CameraConfig camera;
  SensorConfig sensor;
  SurfaceConfig surface;
  TaskConfig task;
  ControllerConfig controller;
  ErrorsConfig errors;
  SimulationConfig simulation;
  ProjectorConfig projector;
  ScanConfig scan;
};

}  // namespace slvs::inline scenario
