// Embedded copy of scenarios/default.toml (must stay identical to it: tests/test_scenario.cpp
// compares the two). To regenerate after editing the file, paste its exact text between the
// raw-string delimiters below.
#include <slvs/sim/scenario_toml.hpp>

namespace slvs {
namespace {

constexpr std::string_view kDefaultScenario =
    R"toml(# slvs default scenario: the reference study of `slvs demo`, and the commented template for new
# scenario files. Every table and key is optional; an absent key takes the built-in default
# (docs/scenario.md lists them). Units: lengths in metres, angles in degrees (`_deg` keys),
# image quantities in pixels, times in seconds. Poses are world-from-camera: a camera-frame
# point P_c is R * P_c + position in the world, R built from a rotation vector in degrees.
# Unknown keys are errors, so typos are caught.

name = "default"  # study name, used in outputs

# Nominal pinhole camera (what the controller believes): u = u0 + fx * x_d, v = v0 + fy * y_d,
# x_d = x (1 + k1 r^2 + k2 r^4), r^2 = x^2 + y^2, (x, y) the normalised image point.
[camera]
width = 640    # image width, pixels (integer >= 1)
height = 480   # image height, pixels (integer >= 1)
fx = 800.0     # focal length along u, pixels (> 0)
fy = 800.0     # focal length along v, pixels (> 0)
u0 = 320.0     # principal point u, pixels
v0 = 240.0     # principal point v, pixels
k1 = 0.0       # radial distortion, coefficient of r^2 (dimensionless)
k2 = 0.0       # radial distortion, coefficient of r^4 (dimensionless)

# Nominal structured-light sensor, in the camera frame.
[sensor]
layout = "cross"   # "cross": four lasers parallel to the optical axis through (L,0,0), (0,L,0),
                   # (-L,0,0), (0,-L,0); "explicit": the [[sensor.laser]] list (at least 3)
half_width = 0.1   # L, distance of the cross lasers from the optical axis, m (> 0)
# Explicit layout: one table per laser (ray origin + mu * direction, mu > 0, camera frame).
# [[sensor.laser]]
# origin = [0.1, 0.0, 0.0]     # ray origin, m
# direction = [0.0, 0.0, 1.0]  # ray direction (non-zero; normalised on load)

# Observed surface, world frame.
[surface]
type = "plane"            # "plane" | "sphere" | "elliptic_cylinder" | "hyperbolic_cylinder" | "quadric"
normal = [0.0, 0.0, 1.0]  # plane: normal (non-zero; normalised on load); here the plane z_w = 0
point = [0.0, 0.0, 0.0]   # plane: a point of the plane, m
# sphere: |P - center| = radius
# center = [0.0, 0.0, 2.0]          # sphere and cylinders: center, m
# radius = 2.0                      # sphere radius, m (> 0)
# cylinders: (x/a)^2 +- (y/b)^2 = 1 in the local frame (x along major_direction, z along axis)
# axis = [0.0, 1.0, 0.0]            # cylinder axis (non-zero; normalised on load)
# major_direction = [1.0, 0.0, 0.0] # direction of the radius a (not parallel to axis)
# radii = [1.0, 1.0]                # (a, b), m (> 0)
# quadric: P' Q P + 2 q' P + q0 = 0
# Q = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]]  # symmetric 3x3 (within 1e-12)
# q = [0.0, 0.0, 0.0]               # linear term
# q0 = -1.0                         # constant term

# Servoing task.
[task]
features = "decoupled"  # feature set: "plane3d" | "points" | "points_combination" |
                        # "area_angles" | "decoupled" | "robust" | "object_points"
desired_depth = 0.6     # depth of the surface along the optical axis at the desired pose, m (> 0)
desired = "taught"      # desired features: "taught" (measured by the true system at the desired
                        # pose) or "model" (computed from the nominal model)
initial_position = [0.05, -0.03, -1.0]  # initial camera position in the world, m
initial_rotation_deg = [20.0, -15.0, 0.0]  # initial camera orientation, rotation vector, degrees
point_coordinates = "xy"  # points features: "xy" (both image coordinates of every spot) or
                          # "epipolar" (the coordinate along each nominal epipolar line)
# Desired pose (world-from-camera). If absent, for laser tasks the camera faces the surface along
# its normal at desired_depth, where the initial optical axis meets it.
# desired_position = [0.0, 0.0, -0.6]      # m
# desired_rotation_deg = [0.0, 0.0, 0.0]   # rotation vector, degrees
# object_points only: the world points (at least 4) and the depth used in the interaction matrix.
# depth = "true"                           # "true" | "desired" | a constant depth in m (> 0)
# [[task.point]]
# position = [0.1, 0.1, 0.0]               # world point, m

# Control law v = -lambda L_hat^+ (s - s*).
[controller]
gain = 1.0              # lambda (the gain at infinity when adaptive), 1/s (> 0)
interaction = "desired" # L_hat: "current" | "desired" | "mean" (of both)
dof = "plane"           # controlled velocities: "plane" (Vz, Wx, Wy) or "all" (V, W)
gain_at_zero = 0.0      # adaptive gain at |e| = 0, 1/s (0 = constant gain; else >= gain)
gain_slope_at_zero = 0.0  # slope of the adaptive gain at |e| = 0 (>= 0)
max_linear_speed = 0.0  # saturation of |V|, m/s (0 = no limit)
max_angular_speed = 0.0 # saturation of |W|, rad/s (0 = no limit)
singular_threshold = 1e-6  # L_hat singular when sigma_r / sigma_1 drops below this, in (0, 1)

# Truth minus belief (all zero: the controller's model is exact).
[errors]
sensor_rotation_deg = [0.0, 0.0, 0.0]    # sensor misalignment rotation vector, degrees
sensor_translation = [0.0, 0.0, 0.0]     # sensor misalignment translation, m
fx_scale = 1.0                           # true fx = fx_scale * fx (> 0)
fy_scale = 1.0                           # true fy = fy_scale * fy (> 0)
u0_offset = 0.0                          # true u0 = u0 + u0_offset, pixels
v0_offset = 0.0                          # true v0 = v0 + v0_offset, pixels
hand_eye_rotation_deg = [0.0, 0.0, 0.0]  # robot applies (R_he V, R_he W), rotation vector, degrees
# Per-laser errors about each laser's origin: none, or exactly one table per laser.
# [[errors.laser]]
# rotation_deg = [0.0, 0.0, 0.0]  # degrees
# translation = [0.0, 0.0, 0.0]   # m

# Closed-loop simulation.
[simulation]
mode = "continuous"  # "continuous" (CVODE integration) or "discrete" (one command per period)
t_final = 20.0       # simulated time, s (> 0)
period = 0.04        # control period (discrete) and output sampling (continuous), s (<= t_final)
rtol = 1e-8          # CVODE relative tolerance, in (0, 1)
atol = 1e-10         # CVODE absolute tolerance (> 0)
tolerance = 1e-6     # converged when |s - s*| < tolerance (> 0)
max_steps = 100000   # CVODE internal steps / discrete periods (integer >= 1)
)toml";

}  // namespace

std::string_view default_scenario_toml() {
  return kDefaultScenario;
}

}  // namespace slvs
