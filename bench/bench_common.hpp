// Shared set-up of the benchmark programs: the default scenario (scenarios/default.toml, embedded
// in the library) with one feature set swapped in, and the object_points variant; registering one
// benchmark per feature set. Everything here runs outside the timed loops.
#pragma once

#include <benchmark/benchmark.h>

#include <array>
#include <optional>
#include <string>

#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/servo/servo_system.hpp>

namespace slvs::bench {

inline constexpr std::array<FeatureSetKind, 6> kLaserSets = {
    FeatureSetKind::kPlane3d,    FeatureSetKind::kPoints,    FeatureSetKind::kPointsCombination,
    FeatureSetKind::kAreaAngles, FeatureSetKind::kDecoupled, FeatureSetKind::kRobust};

// The default scenario (plane z_w = 0, cross sensor, initial pose (0.05, -0.03, -1.0) m and
// (20, -15, 0) deg, L_hat = L*, plane DOF) with `kind` as the feature set. object_points has no
// points in the default file: it takes the four-point square of scenarios/object_points.toml,
// the desired pose 0.6 m in front of it, L_hat with the desired depths, all six DOF, and that
// file's initial pose (-0.1, 0.14, -0.98) m, (8, 6, 10) deg (from the default initial pose the
// square is partly outside the image).
inline Scenario benchmark_scenario(FeatureSetKind kind) {
  Scenario s = parse_scenario(default_scenario_toml(), {}, "default.toml");
  s.task.features = kind;
  if (kind == FeatureSetKind::kObjectPoints) {
    s.task.points = {Eigen::Vector3d(0.1, 0.1, 0.0), Eigen::Vector3d(-0.1, 0.1, 0.0),
                     Eigen::Vector3d(-0.1, -0.1, 0.0), Eigen::Vector3d(0.1, -0.1, 0.0)};
    s.task.desired_position = Eigen::Vector3d(0.0, 0.0, -0.6);
    s.task.desired_rotation_deg = Eigen::Vector3d::Zero();
    s.task.depth = DepthChoice::kDesired;
    s.controller.dof = ControlledDof::kAll;
    s.task.initial_position = Eigen::Vector3d(-0.1, 0.14, -0.98);
    s.task.initial_rotation_deg = Eigen::Vector3d(8.0, 6.0, 10.0);
  }
  validate_scenario(s);
  return s;
}

inline Pose<double> initial_pose(const ServoSystem& system) {
  return pose_from_position_rotation_deg<double>(system.scenario.task.initial_position,
                                                 system.scenario.task.initial_rotation_deg);
}

// Builds the servo system, or marks the benchmark as failed (the caller returns at once).
inline std::optional<ServoSystem> build_or_skip(benchmark::State& state, const Scenario& s) {
  try {
    return build_servo_system(s);
  } catch (const std::exception& e) {
    state.SkipWithError((std::string("build_servo_system: ") + e.what()).c_str());
    return std::nullopt;
  }
}

inline void skip(benchmark::State& state, const std::string& message) {
  state.SkipWithError(message.c_str());
}

// Registers `function(state, kind)` as "<name>/<feature set>" for each of `kinds`, in microseconds.
template <class Function, class Kinds>
void register_per_feature_set(const std::string& name, Function function, const Kinds& kinds) {
  for (FeatureSetKind kind : kinds)
    benchmark::RegisterBenchmark((name + "/" + to_string(kind)).c_str(), function, kind)
        ->Unit(benchmark::kMicrosecond);
}

}  // namespace slvs::bench
