// Programmatic scenarios shared by the tests: surfaces of every kind seen from a working distance,
// random camera poses that keep every spot visible, random truth errors.
#pragma once

#include <functional>
#include <random>
#include <string>

#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/servo/servo_system.hpp>

namespace slvs::testing {

// A surface whose visible part passes through the world origin with normal -z (facing a camera at
// (0, 0, -Z)), with its curvature sign as seen from the camera.
struct SurfaceCase {
  std::string name;
  SurfaceConfig config;
};

inline std::vector<SurfaceCase> surface_cases() {
  const auto sphere = [](double center_z, double radius) {
    SurfaceConfig c;
    c.type = SurfaceType::kSphere;
    c.center = Eigen::Vector3d(0, 0, center_z);
    c.radius = radius;
    return c;
  };
  // Centred at (0, 0, 1), the local x (radius a = radii.x()) along the world z.
  const auto cylinder = [](SurfaceType type, const Eigen::Vector3d& axis,
                           const Eigen::Vector2d& radii) {
    SurfaceConfig c;
    c.type = type;
    c.center = Eigen::Vector3d(0, 0, 1.0);
    c.axis = axis;
    c.major_direction = Eigen::Vector3d::UnitZ();
    c.radii = radii;
    return c;
  };
  SurfaceConfig plane;
  plane.type = SurfaceType::kPlane;
  SurfaceConfig paraboloid;  // z = (x^2 + 2 y^2) / (2 R), R = 1.2
  paraboloid.type = SurfaceType::kQuadric;
  paraboloid.Q = Eigen::Vector3d(1.0 / 2.4, 2.0 / 2.4, 0.0).asDiagonal();
  paraboloid.q = Eigen::Vector3d(0, 0, -0.5);
  paraboloid.q0 = 0.0;
  return {
      {"plane", plane},
      {"sphere_convex", sphere(1.5, 1.5)},    // seen from outside
      {"sphere_concave", sphere(-2.5, 2.5)},  // camera inside
      {"elliptic_cylinder", cylinder(SurfaceType::kEllipticCylinder, Eigen::Vector3d::UnitY(),
                                     Eigen::Vector2d(1.0, 1.6))},
      {"hyperbolic_cylinder", cylinder(SurfaceType::kHyperbolicCylinder, Eigen::Vector3d::UnitX(),
                                       Eigen::Vector2d(1.0, 1.2))},
      {"quadric_paraboloid", paraboloid},
  };
}

inline Scenario base_scenario(FeatureSetKind features, const SurfaceConfig& surface) {
  Scenario s;
  s.name = "test";
  s.surface = surface;
  s.task.features = features;
  s.task.initial_position = Eigen::Vector3d(0.0, 0.0, -0.7);
  s.task.initial_rotation_deg = Eigen::Vector3d::Zero();
  s.task.desired_depth = 0.6;
  if (features == FeatureSetKind::kObjectPoints) {
    for (double x : {-0.1, 0.1})
      for (double y : {-0.1, 0.1}) s.task.points.push_back(Eigen::Vector3d(x, y, 0.0));
    s.task.points.push_back(Eigen::Vector3d(0.03, -0.05, 0.02));
    s.task.desired_position = Eigen::Vector3d(0, 0, -0.6);
    s.task.desired_rotation_deg = Eigen::Vector3d::Zero();
  }
  return s;
}

// The certification tests' scenario: the default plane, the decoupled set with taught s* and L*,
// the camera starting 0.7 m from the plane.
inline Scenario decoupled_taught_scenario() {
  Scenario s;
  s.task.features = FeatureSetKind::kDecoupled;
  s.task.desired = DesiredSource::kTaught;
  s.controller.interaction = InteractionChoice::kDesired;
  s.task.initial_position = Eigen::Vector3d(0.0, 0.0, -0.7);
  return s;
}

// Five non-parallel lasers (explicit layout), for the sets that take any sensor.
inline SensorConfig explicit_five_lasers() {
  SensorConfig c;
  c.layout = SensorLayout::kExplicit;
  c.lasers = {{Eigen::Vector3d(0.08, 0.01, 0.0), Eigen::Vector3d(-0.05, 0.02, 1.0).normalized()},
              {Eigen::Vector3d(-0.02, 0.09, 0.01), Eigen::Vector3d(0.03, -0.06, 1.0).normalized()},
              {Eigen::Vector3d(-0.1, -0.02, 0.0), Eigen::Vector3d(0.08, 0.0, 1.0).normalized()},
              {Eigen::Vector3d(0.01, -0.07, -0.02), Eigen::Vector3d(0.0, 0.1, 1.0).normalized()},
              {Eigen::Vector3d(0.05, 0.05, 0.0), Eigen::Vector3d(-0.04, -0.04, 1.0).normalized()}};
  return c;
}

// Random truth errors of moderate size (misalignment, per laser, intrinsics, distortion).
inline void add_random_errors(Scenario& s, std::mt19937& rng, std::size_t lasers) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto vec = [&](double scale) -> Eigen::Vector3d {
    return Eigen::Vector3d(u(rng), u(rng), u(rng)) * scale;
  };
  s.errors.sensor_rotation_deg = vec(3.0);
  s.errors.sensor_translation = vec(0.01);
  s.errors.lasers.clear();
  for (std::size_t k = 0; k < lasers; ++k) s.errors.lasers.push_back({vec(0.5), vec(0.003)});
  s.errors.fx_scale = 1.0 + 0.1 * u(rng);
  s.errors.fy_scale = 1.0 + 0.1 * u(rng);
  s.errors.u0_offset = 10.0 * u(rng);
  s.errors.v0_offset = 10.0 * u(rng);
  s.errors.hand_eye_rotation_deg = vec(5.0);
  s.camera.k1 = -0.1;
  s.camera.k2 = 0.02;
}

// A random camera pose looking at the world origin region from 0.4-1.0 m, tilted up to 20 deg,
// rotated freely about its axis; returns poses where `accept` holds (at most `tries` draws).
inline std::vector<Pose<double>> random_poses(
    std::mt19937& rng, int wanted, const std::function<bool(const Pose<double>&)>& accept,
    int tries = 20000) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), depth(0.4, 1.0);
  std::vector<Pose<double>> poses;
  for (int i = 0; i < tries && int(poses.size()) < wanted; ++i) {
    const Eigen::Vector3d tilt(20.0 * u(rng), 20.0 * u(rng), 0.0);
    const Eigen::Matrix3d R =
        so3_exp<double>(Eigen::Vector3d(0, 0, kPi * u(rng))) * so3_exp<double>(tilt * kDegToRad);
    const Eigen::Vector3d target(0.05 * u(rng), 0.05 * u(rng), 0.0);
    const Pose<double> pose{R, target - depth(rng) * R.col(2)};
    if (accept(pose)) poses.push_back(pose);
  }
  return poses;
}

// A scenario with every field away from its default: every optional key set, every array of
// tables with entries (3 lasers, 2 object points, 3 laser errors); tests/data/rich_scenario.toml.
inline Scenario rich_scenario() {
  return load_scenario_file(std::string(SLVS_SOURCE_DIR) + "/tests/data/rich_scenario.toml");
}

}  // namespace slvs::testing
