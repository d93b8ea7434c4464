// Parameter sweeps: equilibrium, local stability and a closed-loop simulation at every point of
// a grid (or Monte Carlo sample) over numeric scenario keys.
//
// Points
// - Grid (options.samples unset): the Cartesian product of the ranges options.params, each
//   "KEY=LO:HI:N" giving N values LO + (HI - LO) k / (N - 1) (grid_value); point indices run
//   row-major, the LAST parameter varying fastest.
// - Monte Carlo (options.samples = M): M points, point i drawing every key uniformly in its box
//   [LO, HI] from std::mt19937_64 seeded with a hash of (options.seed, i)
//   (monte_carlo_values): the same points whatever the thread or process count.
// - Keys are any numeric scenario keys (scenario_number / with_scenario_number paths, e.g.
//   "controller.gain", "errors.sensor_rotation_deg[1]"); they must name a number in the base
//   scenario (so "task.depth" needs a numeric depth there).
//
// At each point (sweep_point), independently of every other point:
//   scenario = with_scenario_number(...(base, key_1, v_1)..., key_k, v_k)   (in --param order,
//              each step re-validated)
//   system   = build_servo_system(scenario)
//   simulation  = simulate(system, {full pose, record_samples = false}) from the scenario's
//                 initial pose;
//   equilibrium = find_equilibrium(system, simulation, options.equilibrium) (Newton from its end)
//   stability   = local_stability(system, equilibrium, options.stability)
// outcome: "ok"; "invalid" when the scenario is rejected (ScenarioError from
// with_scenario_number, ServoError or ScenarioError from build_servo_system, e.g. spots lost
// at the initial pose), with the message; "error" when a later stage throws (message prefixed
// by the stage). Invalid and error points still make a row, with the analysis cells empty.
//
// Output (sweep_columns, one CSV row per point in index order, numbers with format_number,
// i.e. "%.17g", booleans 0/1, text cells quoted when needed):
//   index, <key_1> ... <key_k>, outcome, message,
//   eq_kind (converged | stalled | not_found), eq_tilt_deg, eq_depth, eq_tilt_error_deg,
//   eq_depth_error, eq_error_norm,
//   stability (stable | unstable | marginal | no_equilibrium), stability_max_real (max real
//   part of the closed-loop Jacobian's eigenvalues), lhat_l_min_real (min real part of
//   eig(L_hat^+ L_cmd) at the equilibrium),
//   sim_reason, sim_detail, sim_converged, sim_t_final, sim_final_tilt_deg, sim_final_depth,
//   sim_final_error_norm.
// A cell is empty when the value does not exist (no equilibrium, invalid point).
#pragma once

#include <slvs/model/enum_names.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <slvs/analysis/equilibrium.hpp>
#include <slvs/analysis/point_analysis.hpp>
#include <slvs/analysis/stability.hpp>
#include <slvs/parallel/point_runner.hpp>
#include <slvs/scenario/scenario_key.hpp>
#include <slvs/servo/simulate.hpp>

namespace slvs::inline analysis {

struct SweepOptions {
  std::vector<ParamRange> params;      // at least one; counts >= 1 unless Monte Carlo
  std::optional<std::size_t> samples;  // Monte Carlo with this many points (>= 1)
  std::uint64_t seed = 0;              // Monte Carlo seed
  EquilibriumOptions equilibrium;
  StabilityOptions stability;
  PointRunOptions run;  // threads, journal, progress (label defaults to "sweep")
};

// A point's outcome (names as in sweep.csv): ok, invalid (the scenario or system is rejected),
// error (anything else thrown).
enum class SweepOutcome { kOk, kInvalid, kError };
constexpr auto names_of(SweepOutcome) {
  return names_in_order<SweepOutcome>({"ok", "invalid", "error"});
}

struct SweepPoint {
  std::size_t index = 0;
  std::vector<double> values;                   // one per parameter, in options.params order
  SweepOutcome outcome = SweepOutcome::kError;  // see the header comment
  std::string message;                          // why invalid / error
  EquilibriumResult equilibrium;
  StabilityResult stability;
  SimulationSummary simulation;
};

// One row of sweep.csv, typed (sweep_record): what a sweep keeps of a point. The journal and MPI
// carry it as sweep_cells text, read back once on rank 0 (sweep_record_from_row).
struct SweepRecord {
  std::size_t index = 0;
  std::vector<double> values;
  SweepOutcome outcome = SweepOutcome::kError;
  std::string message;
  // The analysis, when outcome is ok (else the defaults):
  EquilibriumKind eq_kind = EquilibriumKind::kNotFound;
  // Present when an equilibrium was found.
  std::optional<double> eq_tilt_deg, eq_depth, eq_tilt_error_deg, eq_depth_error, eq_error_norm;
  StabilityVerdict stability = StabilityVerdict::kNoEquilibrium;
  std::optional<double> stability_max_real, lhat_l_min_real;  // present when computed
  SimulationSummary simulation;  // reason, detail, converged, t_final, final tilt/depth/|e|
};

SweepRecord sweep_record(const SweepPoint& point);

// Counts of outcome, eq_kind, stability, sim_reason.
struct SweepResult : PointResults<SweepRecord> {};

// Checks the options against the base scenario: at least one parameter, no key twice, every key
// a number in `base` (scenario_number), counts given unless Monte Carlo, samples >= 1. Throws
// AnalysisError (one line naming the option).
void check_sweep_options(const Scenario& base, const SweepOptions& options);

// Number of points: the product of the counts, or the number of samples.
std::size_t sweep_size(const SweepOptions& options);

// Parameter values of point `index`.
std::vector<double> sweep_values(const SweepOptions& options, std::size_t index);

// The swept keys, resolved once (ScenarioKey; throws ScenarioError for a bad key).
std::vector<ScenarioKey> sweep_keys(const SweepOptions& options);

// Everything at one point (see the header comment), the keys being sweep_keys(options). Never
// throws for a bad point.
SweepPoint sweep_point(const Scenario& base, const SweepOptions& options,
                       const std::vector<ScenarioKey>& keys, std::size_t index);
// The same, resolving the keys first.
SweepPoint sweep_point(const Scenario& base, const SweepOptions& options, std::size_t index);

// The CSV header cells; the cells of one record after its index; the record of a row
// "<index>,<cells>" (throws std::invalid_argument for a row sweep_cells did not write, naming the
// cell). sweep_cells(sweep_record_from_row(r, n)) is r's cells, byte for byte.
std::vector<std::string> sweep_columns(const SweepOptions& options);
std::string sweep_cells(const SweepRecord& record);
SweepRecord sweep_record_from_row(std::string_view row, std::size_t parameters);

// The key=value lines identifying a sweep for the resume journal: base scenario, ranges, mode,
// seed, analysis options, columns, number of points.
Manifest sweep_manifest(const Scenario& base, const SweepOptions& options);

// Checks the options, then computes every point with run_points (threads, MPI, journal as in
// options.run; the manifest is sweep_manifest's). Throws AnalysisError for bad options.
SweepResult run_sweep(const Scenario& base, const SweepOptions& options);

// sweep.csv: the header row and the rows, '\n' line ends.
std::string sweep_csv(const SweepResult& result);

}  // namespace slvs::inline analysis
