#include <slvs/analysis/sweep.hpp>

#include <slvs/analysis/point_analysis.hpp>

#include <cmath>
#include <iterator>
#include <set>

#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/servo/trajectory_io.hpp>

namespace slvs::inline analysis {

void check_sweep_options(const Scenario& base, const SweepOptions& o) {
  if (o.params.empty())
    throw AnalysisError("--param: at least one parameter range KEY=LO:HI:N is required");
  std::set<std::string> seen;
  for (const ParamRange& r : o.params) {
    const std::string context = "--param '" + range_text(r) + "'";
    if (!seen.insert(r.key).second) throw AnalysisError(context + ": key given twice");
    try {
      (void)ScenarioKey(r.key).get(base);
    } catch (const ScenarioError& e) {
      throw AnalysisError(context + ": not a numeric scenario key (" + e.what() + ")");
    }
    if (!(r.lo <= r.hi) || !std::isfinite(r.lo) || !std::isfinite(r.hi))
      throw AnalysisError(context + ": needs finite LO <= HI");
    if (!o.samples && r.count < 1)
      throw AnalysisError(context +
                          ": missing the number of values (KEY=LO:HI:N; or use --samples)");
  }
  if (o.samples && *o.samples < 1) throw AnalysisError("--samples: must be >= 1");
  (void)sweep_size(o);
}

std::size_t sweep_size(const SweepOptions& o) {
  if (o.samples) return *o.samples;
  std::vector<int> counts;
  for (const ParamRange& r : o.params) counts.push_back(r.count);
  return grid_size(counts);
}

std::vector<double> sweep_values(const SweepOptions& o, std::size_t index) {
  if (o.samples) return monte_carlo_values(o.params, o.seed, index);
  std::vector<int> counts;
  for (const ParamRange& r : o.params) counts.push_back(r.count);
  const std::vector<int> k = grid_indices(counts, index);
  std::vector<double> v;
  for (std::size_t a = 0; a < o.params.size(); ++a) v.push_back(grid_value(o.params[a], k[a]));
  return v;
}

std::vector<ScenarioKey> sweep_keys(const SweepOptions& o) {
  std::vector<ScenarioKey> keys;
  for (const ParamRange& r : o.params) keys.emplace_back(r.key);
  return keys;
}

SweepPoint sweep_point(const Scenario& base, const SweepOptions& o, std::size_t index) {
  return sweep_point(base, o, sweep_keys(o), index);
}

SweepPoint sweep_point(const Scenario& base, const SweepOptions& o,
                       const std::vector<ScenarioKey>& keys, std::size_t index) {
  SweepPoint p;
  p.index = index;
  p.values = sweep_values(o, index);
  std::optional<ServoSystem> sys;
  try {
    Scenario s = base;
    for (std::size_t a = 0; a < o.params.size(); ++a) s = keys[a].with(s, p.values[a]);
    sys.emplace(build_servo_system(s));
  } catch (const ScenarioError& e) {
    p.outcome = SweepOutcome::kInvalid;
    p.message = e.what();
    return p;
  } catch (const ServoError& e) {
    p.outcome = SweepOutcome::kInvalid;
    p.message = e.what();
    return p;
  } catch (const std::exception& e) {
    p.outcome = SweepOutcome::kError;
    p.message = std::string("build_servo_system: ") + e.what();
    return p;
  }
  const char* stage = "simulate";
  try {
    // One full-pose simulation serves both the outcome and the equilibrium's Newton start.
    SimulationOptions sim;
    sim.plant = PlantKind::kFullPose;
    sim.record_samples = false;
    p.simulation = simulate(*sys, sim).summary;
    stage = "find_equilibrium";
    p.equilibrium = find_equilibrium(*sys, p.simulation, o.equilibrium);
    stage = "local_stability";
    p.stability = local_stability(*sys, p.equilibrium, o.stability);
    p.outcome = SweepOutcome::kOk;
  } catch (const std::exception& e) {
    p.outcome = SweepOutcome::kError;
    p.message = std::string(stage) + ": " + e.what();
  }
  return p;
}

namespace {
// The columns of a point's analysis (empty cells for a point whose analysis failed).
constexpr const char* kAnalysisColumns[] = {
    "eq_kind",         "eq_tilt_deg",        "eq_depth",        "eq_tilt_error_deg",
    "eq_depth_error",  "eq_error_norm",      "stability",       "stability_max_real",
    "lhat_l_min_real", "sim_reason",         "sim_detail",      "sim_converged",
    "sim_t_final",     "sim_final_tilt_deg", "sim_final_depth", "sim_final_error_norm"};
}  // namespace

std::vector<std::string> sweep_columns(const SweepOptions& o) {
  std::vector<std::string> c{"index"};
  for (const ParamRange& r : o.params) c.push_back(r.key);
  c.insert(c.end(), {"outcome", "message"});
  c.insert(c.end(), std::begin(kAnalysisColumns), std::end(kAnalysisColumns));
  return c;
}

SweepRecord sweep_record(const SweepPoint& p) {
  SweepRecord r;
  r.index = p.index;
  r.values = p.values;
  r.outcome = p.outcome;
  r.message = p.message;
  if (p.outcome != SweepOutcome::kOk) return r;
  const EquilibriumResult& eq = p.equilibrium;
  r.eq_kind = eq.kind;
  if (eq.found) {
    r.eq_tilt_deg = eq.tilt_deg;
    r.eq_depth = eq.depth;
    r.eq_tilt_error_deg = eq.tilt_error_deg;
    r.eq_depth_error = eq.depth_error;
    r.eq_error_norm = eq.error_norm;
  }
  const StabilityResult& st = p.stability;
  r.stability = st.verdict;
  if (!st.eigenvalues.empty()) r.stability_max_real = st.max_real_part;
  if (!st.interaction_eigenvalues.empty()) r.lhat_l_min_real = st.min_interaction_real_part;
  r.simulation = p.simulation;
  return r;
}

std::string sweep_cells(const SweepRecord& r) {
  CellWriter c;
  for (const double v : r.values) c.number(v);
  c.text(to_string(r.outcome));
  c.text(r.message);
  if (r.outcome != SweepOutcome::kOk) {
    c.empty(int(std::size(kAnalysisColumns)));
    return c.take();
  }
  c.text(to_string(r.eq_kind));
  for (const auto* v :
       {&r.eq_tilt_deg, &r.eq_depth, &r.eq_tilt_error_deg, &r.eq_depth_error, &r.eq_error_norm})
    c.optional_number(*v);
  c.text(to_string(r.stability));
  c.optional_number(r.stability_max_real);
  c.optional_number(r.lhat_l_min_real);
  const SimulationSummary& sim = r.simulation;
  c.text(to_string(sim.reason));
  c.text(sim.detail);
  c.flag(sim.converged);
  for (const double v : {sim.t_final, sim.final_tilt_deg, sim.final_depth, sim.final_error_norm})
    c.number(v);
  return c.take();
}

SweepRecord sweep_record_from_row(std::string_view row, std::size_t parameters) {
  CellReader c(row);
  SweepRecord r;
  r.index = c.index();
  for (std::size_t k = 0; k < parameters; ++k) r.values.push_back(c.number());
  r.outcome = c.choice<SweepOutcome>();
  r.message = c.text();
  if (r.outcome != SweepOutcome::kOk) {
    c.skip(int(std::size(kAnalysisColumns)));
  } else {
    r.eq_kind = c.choice<EquilibriumKind>();
    for (auto* v :
         {&r.eq_tilt_deg, &r.eq_depth, &r.eq_tilt_error_deg, &r.eq_depth_error, &r.eq_error_norm})
      *v = c.optional_number();
    r.stability = c.choice<StabilityVerdict>();
    r.stability_max_real = c.optional_number();
    r.lhat_l_min_real = c.optional_number();
    SimulationSummary& sim = r.simulation;
    sim.reason = c.choice<StopReason>();
    sim.detail = c.text();
    sim.converged = c.flag();
    for (double* v : {&sim.t_final, &sim.final_tilt_deg, &sim.final_depth, &sim.final_error_norm})
      *v = c.number();
  }
  c.finish();
  return r;
}

Manifest sweep_manifest(const Scenario& base, const SweepOptions& o) {
  const EquilibriumOptions& e = o.equilibrium;
  return point_manifest(
      "sweep", base,
      {{"params", ranges_text(o.params)},
       {"mode", o.samples ? "monte_carlo" : "grid"},
       {"samples", o.samples ? std::to_string(*o.samples) : ""},
       {"seed", o.samples ? std::to_string(o.seed) : ""},
       {"equilibrium", format_number(e.tolerance) + " " + std::to_string(e.max_iterations) + " " +
                           format_number(e.cancel_tolerance) + " " +
                           (e.start_from_simulation ? "1" : "0")},
       {"stability", format_number(o.stability.margin) + " " + format_number(o.stability.fd_step)}},
      sweep_columns(o), sweep_size(o));
}

SweepResult run_sweep(const Scenario& base, const SweepOptions& options) {
  check_sweep_options(base, options);
  SweepResult result;
  result.columns = sweep_columns(options);
  const std::vector<ScenarioKey> keys = sweep_keys(options);
  result.points = run_point_records(
      sweep_size(options), options.run, "sweep", sweep_manifest(base, options),
      [&](std::size_t i) { return sweep_record(sweep_point(base, options, keys, i)); },
      [](const SweepRecord& r) { return sweep_cells(r); },
      [&](std::string_view row) { return sweep_record_from_row(row, keys.size()); }, result.run);
  for (const SweepRecord& r : result.points) {
    const bool analysed = r.outcome == SweepOutcome::kOk;  // else the cells are empty: ""
    ++result.counts["outcome"][to_string(r.outcome)];
    ++result.counts["eq_kind"][analysed ? to_string(r.eq_kind) : ""];
    ++result.counts["stability"][analysed ? to_string(r.stability) : ""];
    ++result.counts["sim_reason"][analysed ? to_string(r.simulation.reason) : ""];
  }
  return result;
}

std::string sweep_csv(const SweepResult& result) {
  return point_csv(result, sweep_cells);
}

}  // namespace slvs::inline analysis
