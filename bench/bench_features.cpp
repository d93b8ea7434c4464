// Cost of the features and their interaction matrix, per laser feature set, at the default
// initial pose of the default scenario (plane z_w = 0, cross sensor):
//   BM_FeaturesAndL/<set>       s = feature_value + closed-form L = true_interaction, from a
//                               precomputed LaserMeasurement (the spots are already cast).
//   BM_FiniteDifferenceL/<set>  the baseline, same inputs and outputs: s from the same
//                               measurement, L by central differences of s along the six camera
//                               screw directions (12 extra spot casts + feature evaluations).
//   BM_EvaluatePose/<set>       everything one control step needs: spots, s, L, L_hat, control
//                               (also object_points).
// Every benchmark checks its result before and after the timed loop: L closed form agrees with
// the finite differences, the evaluation is valid and its control finite, the timed loop
// reproduced the untimed result.
#include <cmath>
#include <string>

#include "bench_common.hpp"

namespace slvs::bench {
namespace {

constexpr double kStep = 1e-6;  // finite-difference step (m, rad), as in the property tests

struct FeatureCase {
  ServoSystem system;
  Pose<double> pose;
  LaserMeasurement<double> measurement;
};

std::optional<FeatureCase> feature_case(benchmark::State& state, FeatureSetKind kind) {
  std::optional<ServoSystem> system = build_or_skip(state, benchmark_scenario(kind));
  if (!system) return std::nullopt;
  FeatureCase c{std::move(*system), {}, {}};
  c.pose = initial_pose(c.system);
  c.measurement = measure_spots(c.system.true_sensor, c.system.true_camera, c.system.model_camera,
                                pulled_back(c.system.surface_world, c.pose));
  if (!c.measurement.all_visible) {
    skip(state, "spot " + std::to_string(c.measurement.first_lost + 1) +
                    " not visible at the initial pose");
    return std::nullopt;
  }
  return c;
}

// What a user without the closed form does: s at the pose, then s at pose * exp(+-h e_j).
// Returns false when a perturbed spot is not visible.
bool finite_difference_L(const FeatureCase& c, Eigen::VectorXd& s, Eigen::MatrixXd& L) {
  const ServoSystem& sys = c.system;
  s = feature_value<double>(sys.features, c.measurement.measured);
  L.resize(s.size(), 6);
  for (int j = 0; j < 6; ++j) {
    Eigen::VectorXd side[2];
    for (int k = 0; k < 2; ++k) {
      Vec6<double> xi = Vec6<double>::Zero();
      xi(j) = k == 0 ? kStep : -kStep;
      const LaserMeasurement<double> m =
          measure_spots(sys.true_sensor, sys.true_camera, sys.model_camera,
                        pulled_back(sys.surface_world, c.pose * se3_exp<double>(xi)));
      if (!m.all_visible) return false;
      side[k] = feature_value<double>(sys.features, m.measured);
    }
    L.col(j) = (side[0] - side[1]) / (2 * kStep);
  }
  return true;
}

void closed_form_L(const FeatureCase& c, Eigen::VectorXd& s, MatX6<double>& L) {
  const ServoSystem& sys = c.system;
  s = feature_value<double>(sys.features, c.measurement.measured);
  L = true_interaction(sys.features, sys.true_sensor, sys.true_camera, sys.model_camera,
                       c.measurement);
}

// Closed form vs finite differences at the benchmark pose (same criterion as the tests).
bool check_against_fd(benchmark::State& state, const FeatureCase& c) {
  Eigen::VectorXd s, s_fd;
  MatX6<double> L;
  Eigen::MatrixXd L_fd;
  closed_form_L(c, s, L);
  if (!finite_difference_L(c, s_fd, L_fd)) {
    skip(state, "a perturbed spot is not visible");
    return false;
  }
  if (!s.allFinite() || !L.allFinite() || !L_fd.allFinite()) {
    skip(state, "non-finite s or L");
    return false;
  }
  const double scale = std::max(1.0, L.cwiseAbs().maxCoeff());
  if (!((L - L_fd).cwiseAbs().maxCoeff() < 1e-6 * scale)) {
    skip(state, "closed-form L and finite differences disagree");
    return false;
  }
  return true;
}

void BM_FeaturesAndL(benchmark::State& state, FeatureSetKind kind) {
  std::optional<FeatureCase> c = feature_case(state, kind);
  if (!c || !check_against_fd(state, *c)) return;
  Eigen::VectorXd s_ref;
  MatX6<double> L_ref;
  closed_form_L(*c, s_ref, L_ref);
  Eigen::VectorXd s;
  MatX6<double> L;
  for (auto _ : state) {
    closed_form_L(*c, s, L);
    benchmark::DoNotOptimize(s.data());
    benchmark::DoNotOptimize(L.data());
    benchmark::ClobberMemory();
  }
  if (s != s_ref || L != L_ref) skip(state, "timed result differs from the checked one");
  state.counters["features"] = double(s_ref.size());
}

void BM_FiniteDifferenceL(benchmark::State& state, FeatureSetKind kind) {
  std::optional<FeatureCase> c = feature_case(state, kind);
  if (!c || !check_against_fd(state, *c)) return;
  Eigen::VectorXd s_ref, s;
  Eigen::MatrixXd L_ref, L;
  finite_difference_L(*c, s_ref, L_ref);
  for (auto _ : state) {
    if (!finite_difference_L(*c, s, L)) {
      skip(state, "a perturbed spot is not visible");
      return;
    }
    benchmark::DoNotOptimize(s.data());
    benchmark::DoNotOptimize(L.data());
    benchmark::ClobberMemory();
  }
  if (s != s_ref || L != L_ref) skip(state, "timed result differs from the checked one");
  state.counters["features"] = double(s_ref.size());
}

bool usable(const Evaluation& ev) {
  return ev.valid && ev.s.allFinite() && ev.L.allFinite() && ev.v_applied.allFinite();
}

void BM_EvaluatePose(benchmark::State& state, FeatureSetKind kind) {
  std::optional<ServoSystem> sys = build_or_skip(state, benchmark_scenario(kind));
  if (!sys) return;
  const Pose<double> pose = initial_pose(*sys);
  const Evaluation ref = evaluate_pose(*sys, pose);
  if (!usable(ref)) {
    skip(state, "invalid evaluation at the initial pose: " + ref.invalid_reason);
    return;
  }
  Evaluation ev;
  for (auto _ : state) {
    ev = evaluate_pose(*sys, pose);
    benchmark::DoNotOptimize(ev);
    benchmark::ClobberMemory();
  }
  if (!usable(ev) || ev.v_applied != ref.v_applied || ev.L != ref.L)
    skip(state, "timed evaluation differs from the checked one");
  state.counters["features"] = double(ref.s.size());
}

const bool registered = [] {
  register_per_feature_set("BM_FeaturesAndL", BM_FeaturesAndL, kLaserSets);
  register_per_feature_set("BM_FiniteDifferenceL", BM_FiniteDifferenceL, kLaserSets);
  register_per_feature_set("BM_EvaluatePose", BM_EvaluatePose, kLaserSets);
  register_per_feature_set("BM_EvaluatePose", BM_EvaluatePose,
                           std::array<FeatureSetKind, 1>{FeatureSetKind::kObjectPoints});
  return true;
}();

}  // namespace
}  // namespace slvs::bench
