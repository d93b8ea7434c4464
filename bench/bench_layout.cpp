// Cost of one layout evaluation (analysis/layout.hpp) on the default scenario, points features,
// CLI default settings (Zmin = 0.7 Z*, Zmax = 1.5 Z*, 28 constraint sample planes):
//   BM_LayoutTerm/<term>/N        constraints + one objective term, the unit an optimiser pays
//                                 per evaluation; items_per_second = evaluations per second.
//   BM_LayoutDecodeEvaluate/N     the full NLopt callback (decode a design vector + evaluate),
//                                 conditioning objective.
// N lasers: the regular N-gon of parallel lasers at 0.1 m (the cross for N = 4), tilted outwards
// by 2 degrees so that nothing is degenerate. Every benchmark checks that the objective is finite
// before timing and that the timed loop reproduced it.
#include <cmath>

#include <slvs/analysis/layout.hpp>

#include "bench_common.hpp"

namespace slvs::bench {
namespace {

LayoutProblem problem(LayoutObjective objective, int lasers) {
  LayoutProblem p;
  p.scenario = parse_scenario(default_scenario_toml(), {}, "default.toml");
  p.features = FeatureSetKind::kPoints;
  p.objectives = {{objective, 1.0}};
  p.lasers = lasers;
  p.min_depth = 0.7 * p.scenario.task.desired_depth;
  p.max_depth = 1.5 * p.scenario.task.desired_depth;
  return p;
}

LaserSensor<double> test_sensor(const LayoutEvaluator& ev) {
  LaserSensor<double> s = ev.regular_polygon();
  for (auto& l : s) {
    const Eigen::Vector3d radial = Eigen::Vector3d(l.origin.x(), l.origin.y(), 0).normalized();
    l.direction =
        (std::cos(2 * kDegToRad) * Eigen::Vector3d::UnitZ() + std::sin(2 * kDegToRad) * radial)
            .normalized();
  }
  return s;
}

void BM_LayoutTerm(benchmark::State& state, LayoutObjective objective) {
  const int lasers = int(state.range(0));
  const LayoutEvaluator ev(problem(objective, lasers));
  const LaserSensor<double> sensor = test_sensor(ev);
  const LayoutEvaluation reference = ev.evaluate(sensor);
  if (!std::isfinite(reference.objective) || reference.constraints.empty())
    return skip(state, "the objective of the test layout is not finite");
  double last = 0.0;
  for (auto _ : state) {
    const LayoutEvaluation e = ev.evaluate(sensor);
    last = e.objective;  // read after the loop: the work cannot be dropped
    benchmark::DoNotOptimize(e.constraints.data());
  }
  if (last != reference.objective) return skip(state, "the timed loop changed the result");
  state.SetItemsProcessed(state.iterations());
  state.counters["objective"] = reference.objective;
}

void BM_LayoutDecodeEvaluate(benchmark::State& state) {
  const int lasers = int(state.range(0));
  const LayoutEvaluator ev(problem(LayoutObjective::kConditioning, lasers));
  const std::vector<double> z = ev.encode(test_sensor(ev));
  const double reference = ev.evaluate(ev.decode(z)).objective;
  double last = 0.0;
  for (auto _ : state) {
    const LayoutEvaluation e = ev.evaluate(ev.decode(z));
    last = e.objective;  // read after the loop: the work cannot be dropped
    benchmark::DoNotOptimize(e.constraints.data());
  }
  if (last != reference) return skip(state, "the timed loop changed the result");
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK_CAPTURE(BM_LayoutTerm, conditioning, LayoutObjective::kConditioning)
    ->Arg(3)
    ->Arg(4)
    ->Arg(8);
BENCHMARK_CAPTURE(BM_LayoutTerm, decoupling, LayoutObjective::kDecoupling)->Arg(4);
BENCHMARK_CAPTURE(BM_LayoutTerm, noise, LayoutObjective::kNoise)->Arg(4)->Arg(8);
BENCHMARK_CAPTURE(BM_LayoutTerm, worst_tilt, LayoutObjective::kWorstTilt)
    ->Arg(4)
    ->Arg(8)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LayoutTerm, convergence, LayoutObjective::kConvergence)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LayoutDecodeEvaluate)->Arg(4)->Arg(8);

}  // namespace
}  // namespace slvs::bench
