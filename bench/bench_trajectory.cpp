// Whole closed-loop trajectories of the default scenario (decoupled set, plane z_w = 0) from the
// default initial pose to convergence (|s - s*| < 1e-6, t_final = 20 s), without recording
// samples; items_per_second = trajectories per second.
//   BM_Trajectory/continuous_full_pose  CVODE on the pose (7 states), events for convergence
//   BM_Trajectory/continuous_planar     CVODE on the plane (alpha, beta, gamma)
//   BM_Trajectory/discrete_full_pose    zero-order hold, period 0.04 s, T exp(period v)
//   BM_Trajectory/discrete_planar       the same on the plane
// A run that does not converge stops the benchmark with an error. Counters: sim_steps (CVODE
// internal steps or periods) and t_converged (simulated seconds to convergence).
#include <string>

#include <slvs/servo/simulate.hpp>

#include "bench_common.hpp"

namespace slvs::bench {
namespace {

void BM_Trajectory(benchmark::State& state, SimulationMode mode, PlantKind plant) {
  Scenario scenario = benchmark_scenario(FeatureSetKind::kDecoupled);
  scenario.simulation.mode = mode;
  scenario.simulation.tolerance = 1e-6;
  scenario.simulation.t_final = 20.0;
  scenario.simulation.period = 0.04;
  std::optional<ServoSystem> sys = build_or_skip(state, scenario);
  if (!sys) return;
  const SimulationOptions options{plant, /*record_samples=*/false};
  SimulationSummary summary;
  for (auto _ : state) {
    SimulationResult result = simulate(*sys, options);
    if (!result.summary.converged) {
      const SimulationSummary& s = result.summary;
      skip(state, "did not converge: " + std::string(to_string(s.reason)) +
                      (s.detail.empty() ? "" : ": " + s.detail));
      return;
    }
    summary = result.summary;
    benchmark::DoNotOptimize(result);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["sim_steps"] = double(summary.steps);
  state.counters["t_converged"] = summary.t_final;
}

const bool registered = [] {
  struct Case {
    const char* name;
    SimulationMode mode;
    PlantKind plant;
  };
  for (const Case& c :
       {Case{"continuous_full_pose", SimulationMode::kContinuous, PlantKind::kFullPose},
        Case{"continuous_planar", SimulationMode::kContinuous, PlantKind::kPlanar},
        Case{"discrete_full_pose", SimulationMode::kDiscrete, PlantKind::kFullPose},
        Case{"discrete_planar", SimulationMode::kDiscrete, PlantKind::kPlanar}})
    benchmark::RegisterBenchmark((std::string("BM_Trajectory/") + c.name).c_str(), BM_Trajectory,
                                 c.mode, c.plant)
        ->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace
}  // namespace slvs::bench
