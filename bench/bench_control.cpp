// One discrete control period at the default initial pose of the default scenario:
//   BM_ControlStep/<set>        evaluate_pose (spots, s, L, L_hat, control) + the pose update
//                               T_{k+1} = T_k exp(period v) (full-pose plant).
//   BM_ControlStepPlanar/<set>  evaluate_plane on the true plane in the camera frame + the same
//                               rigid motion applied to the plane (reduced planar plant).
// Both start from the same state every iteration (the step is deterministic). Checked before
// and after the timed loop: the evaluation is valid, the command finite, the step lowers |s - s*|
// and the timed loop reproduced the untimed step.
#include <string>

#include "bench_common.hpp"

namespace slvs::bench {
namespace {

bool usable(const Evaluation& ev) {
  return ev.valid && ev.v_applied.allFinite();
}

Pose<double> pose_step(const ServoSystem& sys, const Pose<double>& pose, Evaluation& ev) {
  ev = evaluate_pose(sys, pose);
  return pose * se3_exp<double>(Vec6<double>(ev.v_applied * sys.scenario.simulation.period));
}

PlaneDepth<double> plane_step(const ServoSystem& sys, const PlaneDepth<double>& plane,
                              Evaluation& ev) {
  ev = evaluate_plane(sys, plane);
  return plane_depth_form(plane_normal_form(plane).pulled_back(
      se3_exp<double>(Vec6<double>(ev.v_applied * sys.scenario.simulation.period))));
}

bool same(const Pose<double>& a, const Pose<double>& b) {
  return a.R == b.R && a.p == b.p;
}
bool same(const PlaneDepth<double>& a, const PlaneDepth<double>& b) {
  return a.alpha == b.alpha && a.beta == b.beta && a.gamma == b.gamma;
}

// Runs the step once untimed, checks it, times it, checks the timed result.
template <class State, class Step, class Evaluate>
void run_step(benchmark::State& state, const State& x0, Step step, Evaluate evaluate) {
  Evaluation ev0, ev;
  const State x1 = step(x0, ev0);
  if (!usable(ev0)) {
    skip(state, "invalid evaluation at the initial state: " + ev0.invalid_reason);
    return;
  }
  const Evaluation after = evaluate(x1);
  if (!after.valid || !(after.e.norm() < ev0.e.norm())) {
    skip(state, "the step does not lower |s - s*|");
    return;
  }
  State x = x0;
  for (auto _ : state) {
    x = step(x0, ev);
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(ev);
    benchmark::ClobberMemory();
  }
  if (!usable(ev) || !same(x, x1)) skip(state, "timed step differs from the checked one");
  state.counters["error_before"] = ev0.e.norm();
  state.counters["error_after"] = after.e.norm();
}

void BM_ControlStep(benchmark::State& state, FeatureSetKind kind) {
  std::optional<ServoSystem> sys = build_or_skip(state, benchmark_scenario(kind));
  if (!sys) return;
  run_step(
      state, initial_pose(*sys),
      [&](const Pose<double>& p, Evaluation& ev) { return pose_step(*sys, p, ev); },
      [&](const Pose<double>& p) { return evaluate_pose(*sys, p); });
}

void BM_ControlStepPlanar(benchmark::State& state, FeatureSetKind kind) {
  std::optional<ServoSystem> sys = build_or_skip(state, benchmark_scenario(kind));
  if (!sys) return;
  run_step(
      state, plane_in_camera(*sys, initial_pose(*sys)),
      [&](const PlaneDepth<double>& p, Evaluation& ev) { return plane_step(*sys, p, ev); },
      [&](const PlaneDepth<double>& p) { return evaluate_plane(*sys, p); });
}

const bool registered = [] {
  const std::array<FeatureSetKind, 2> sets = {FeatureSetKind::kDecoupled, FeatureSetKind::kRobust};
  register_per_feature_set("BM_ControlStep", BM_ControlStep, sets);
  register_per_feature_set("BM_ControlStepPlanar", BM_ControlStepPlanar, sets);
  return true;
}();

}  // namespace
}  // namespace slvs::bench
