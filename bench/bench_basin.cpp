// Basin points per second on one core (analysis/basin.hpp): the default scenario (decoupled
// features, plane z = 0, default initial depth), run through run_points with one thread, no
// journal, no progress. Two fixed grids:
//   converging  7 x 7 starts over +-40 deg: every start converges (the typical interior point);
//   default     9 x 9 starts over +-80 deg (the default range of `slvs basin`, coarser): interior
//               starts converge, outer ones lose a spot at once or on the way.
// Planar plant (what `slvs basin` uses here) and full pose (--full-pose), for their ratio.
// points_per_second is per CPU second of the (single) computing thread, so a busy machine does
// not distort it much.
// The MPI speed-up (2 ranks against 1) is measured by bench/run_mpi_speedup.sh.
#include <benchmark/benchmark.h>

#include <slvs/analysis/basin.hpp>
#include <slvs/scenario/scenario_toml.hpp>

namespace {

slvs::BasinOptions grid_options(bool wide, bool full_pose) {
  slvs::BasinOptions o;
  const double half = wide ? 80.0 : 40.0;
  const int n = wide ? 9 : 7;
  o.tilt_x = {"tilt_x", -half, half, n};
  o.tilt_y = {"tilt_y", -half, half, n};
  o.full_pose = full_pose;
  o.run.threads = 1;
  o.run.progress = false;
  return o;
}

void BM_BasinPoints(benchmark::State& state) {
  const bool wide = state.range(0) != 0;
  const bool full_pose = state.range(1) != 0;
  const slvs::BasinOptions o = grid_options(wide, full_pose);
  const slvs::Scenario base = slvs::parse_scenario(slvs::default_scenario_toml(), {}, "default");
  std::size_t points = 0;
  for (auto _ : state) {
    const slvs::BasinResult r = slvs::run_basin(base, o);
    benchmark::DoNotOptimize(r.points.data());
    points += r.points.size();
  }
  state.counters["points_per_second"] =
      benchmark::Counter(double(points), benchmark::Counter::kIsRate);
  state.SetLabel(std::string(wide ? "default 9x9 +-80 deg" : "converging 7x7 +-40 deg") + ", " +
                 (full_pose ? "full pose" : "planar"));
}

BENCHMARK(BM_BasinPoints)
    ->ArgNames({"wide", "full_pose"})
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
