#include <slvs/analysis/basin.hpp>
#include <slvs/analysis/point_analysis.hpp>
#include <slvs/analysis/point_cells.hpp>

#include <cmath>
#include <iterator>
#include <limits>
#include <set>

#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/servo/trajectory_io.hpp>

namespace slvs::inline analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void check_range(const ParamRange& r, const std::string& option) {
  const std::string context = option + " '" + range_text(r) + "'";
  if (!std::isfinite(r.lo) || !std::isfinite(r.hi) || r.lo > r.hi)
    throw AnalysisError(context + ": needs finite LO <= HI");
  if (r.count < 1) throw AnalysisError(context + ": needs N >= 1 (KEY=LO:HI:N)");
}

}  // namespace

PlantKind basin_plant(const ServoSystem& sys, bool full_pose) {
  return !full_pose && sys.surface_is_plane && !sys.object_task ? PlantKind::kPlanar
                                                                : PlantKind::kFullPose;
}

Eigen::Vector3d desired_axis_point(const ServoSystem& sys) {
  double tilt = 0.0, depth = 0.0;
  axis_tilt_and_depth(pulled_back(sys.surface_world, sys.desired_pose), tilt, depth);
  if (!std::isfinite(depth))
    throw ServoError("basin: the desired pose's optical axis misses the surface");
  return sys.desired_pose.p + depth * sys.desired_pose.R.col(2);
}

Pose<double> basin_start_pose(const ServoSystem& sys, double tilt_x_deg, double tilt_y_deg,
                              double depth) {
  const Eigen::Vector3d P = desired_axis_point(sys);
  Pose<double> pose;
  pose.R = sys.desired_pose.R * so3_exp<double>(Eigen::Vector3d(tilt_x_deg * kDegToRad, 0.0, 0.0)) *
           so3_exp<double>(Eigen::Vector3d(0.0, tilt_y_deg * kDegToRad, 0.0));
  pose.p = P - depth * pose.R.col(2);
  return pose;
}

BasinClass basin_class(const ServoSystem& sys, const SimulationResult& sim,
                       const BasinOptions& options, double& speed) {
  const SimulationSummary& s = sim.summary;
  speed = kNaN;
  double gain = kNaN, margin = kNaN;
  if (!sim.samples.empty()) {
    const Evaluation& ev = sim.samples.back().evaluation;
    margin = ev.validity_margin;
    if (ev.valid) {
      speed = ev.v_applied.norm();
      gain = ev.gain;
    }
  }
  if (s.reason == StopReason::kConverged) return BasinClass::kConverged;
  if (s.reason == StopReason::kSpotLost) return BasinClass::kSpotLost;
  if (s.reason == StopReason::kIntegrationFailure && margin < options.boundary_margin)
    return BasinClass::kSpotLost;
  // diverged, integration_failure, lhat_singular
  if (s.reason != StopReason::kTimeLimit) return BasinClass::kDiverged;
  const double e = s.final_error_norm;
  if (!std::isfinite(e) || !std::isfinite(speed)) return BasinClass::kDiverged;
  if (e > sys.scenario.simulation.tolerance && speed <= options.stall_ratio * gain * e)
    return BasinClass::kStalled;
  return BasinClass::kTimeLimit;
}

void set_basin_grid(BasinOptions& o, const std::vector<std::string>& texts) {
  std::set<std::string> seen;
  for (const std::string& text : texts) {
    const ParamRange r = parse_param_range(text, "--grid", true);
    if (!seen.insert(r.key).second)
      throw AnalysisError("--grid '" + text + "': " + r.key + " given twice");
    if (r.key == "tilt_x")
      o.tilt_x = r;
    else if (r.key == "tilt_y")
      o.tilt_y = r;
    else if (r.key == "depth")
      o.depth = r;
    else
      throw AnalysisError("--grid '" + text + "': unknown axis '" + r.key +
                          "' (expected one of: tilt_x, tilt_y, depth; other keys go in --param)");
  }
}

BasinSetup prepare_basin(const Scenario& base, const BasinOptions& o) {
  check_range(o.tilt_x, "--grid");
  check_range(o.tilt_y, "--grid");
  if (o.depth) {
    check_range(*o.depth, "--grid");
    if (o.depth->lo <= 0)
      throw AnalysisError("--grid '" + range_text(*o.depth) + "': depth must be > 0");
  }
  if (!(o.stall_ratio >= 0) || !std::isfinite(o.stall_ratio))
    throw AnalysisError("basin: stall ratio must be a finite number >= 0");
  if (!(o.boundary_margin >= 0) || !std::isfinite(o.boundary_margin))
    throw AnalysisError("basin: boundary margin must be a finite number >= 0");
  std::set<std::string> seen;
  for (const ParamRange& r : o.params) {
    const std::string context = "--param '" + range_text(r) + "'";
    check_range(r, "--param");
    if (!seen.insert(r.key).second) throw AnalysisError(context + ": key given twice");
    try {
      (void)ScenarioKey(r.key).get(base);
    } catch (const ScenarioError& e) {
      throw AnalysisError(context + ": not a numeric scenario key (" + e.what() + ")");
    }
  }

  BasinSetup setup;
  setup.base = base;
  setup.system.emplace(build_servo_system(base));
  const ServoSystem& sys = *setup.system;
  (void)desired_axis_point(sys);
  double tilt = 0.0;
  const Pose<double> start = pose_from_position_rotation_deg<double>(
      base.task.initial_position, base.task.initial_rotation_deg);
  axis_tilt_and_depth(pulled_back(sys.surface_world, start), tilt, setup.initial_depth);
  if (!o.depth && !(setup.initial_depth > 0))
    throw ServoError("basin: the initial optical axis misses the surface; give --grid depth=...");
  setup.plant = basin_plant(sys, o.full_pose);
  setup.axes = o.params;
  for (const ParamRange& r : o.params) setup.keys.emplace_back(r.key);
  setup.axes.push_back(
      o.depth.value_or(ParamRange{"depth", setup.initial_depth, setup.initial_depth, 1}));
  setup.axes.push_back(o.tilt_x);
  setup.axes.push_back(o.tilt_y);
  (void)basin_size(setup);
  return setup;
}

std::size_t basin_size(const BasinSetup& setup) {
  std::vector<int> counts;
  for (const ParamRange& r : setup.axes) counts.push_back(r.count);
  return grid_size(counts);
}

BasinPoint basin_point(const BasinSetup& setup, const BasinOptions& o, std::size_t index) {
  BasinPoint p;
  p.index = index;
  std::vector<int> counts;
  for (const ParamRange& r : setup.axes) counts.push_back(r.count);
  const std::vector<int> k = grid_indices(counts, index);
  const std::size_t n = o.params.size();
  for (std::size_t a = 0; a < n; ++a) p.values.push_back(grid_value(setup.axes[a], k[a]));
  p.depth = grid_value(setup.axes[n], k[n]);
  p.tilt_x_deg = grid_value(setup.axes[n + 1], k[n + 1]);
  p.tilt_y_deg = grid_value(setup.axes[n + 2], k[n + 2]);
  p.t_final = p.final_error_norm = p.final_speed = p.final_tilt_deg = p.final_depth = kNaN;

  std::optional<ServoSystem> own;
  if (n > 0) {
    try {
      Scenario s = setup.base;
      for (std::size_t a = 0; a < n; ++a) s = setup.keys[a].with(s, p.values[a]);
      own.emplace(build_servo_system(s));
    } catch (const std::exception& e) {
      p.cls = BasinClass::kInvalid;
      p.detail = e.what();
      return p;
    }
  }
  const ServoSystem& sys = own ? *own : *setup.system;
  try {
    const Pose<double> start = basin_start_pose(sys, p.tilt_x_deg, p.tilt_y_deg, p.depth);
    SimulationOptions so;
    so.plant = basin_plant(sys, o.full_pose);
    so.record_samples = true;  // the last sample gives the final speed and gain
    const SimulationResult sim = simulate(sys, so, start);
    p.cls = basin_class(sys, sim, o, p.final_speed);
    const SimulationSummary& s = sim.summary;
    p.reason = s.reason;
    p.detail = s.detail;
    p.t_final = s.t_final;
    p.final_error_norm = s.final_error_norm;
    p.final_tilt_deg = s.final_tilt_deg;
    p.final_depth = s.final_depth;
    p.steps = s.steps;
  } catch (const std::exception& e) {
    p.cls = BasinClass::kInvalid;
    p.detail = e.what();
  }
  return p;
}

namespace {
// The columns of a start's simulation (empty cells for an invalid start).
constexpr const char* kSimulationColumns[] = {"t_converged", "t_final",        "final_error_norm",
                                              "final_speed", "final_tilt_deg", "final_depth",
                                              "steps"};
}  // namespace

std::vector<std::string> basin_columns(const BasinOptions& o) {
  std::vector<std::string> c{"index", "tilt_x_deg", "tilt_y_deg", "depth"};
  for (const ParamRange& r : o.params) c.push_back(r.key);
  c.insert(c.end(), {"class", "reason", "detail"});
  c.insert(c.end(), std::begin(kSimulationColumns), std::end(kSimulationColumns));
  return c;
}

std::string basin_cells(const BasinPoint& p) {
  CellWriter c;
  for (const double v : {p.tilt_x_deg, p.tilt_y_deg, p.depth}) c.number(v);
  for (const double v : p.values) c.number(v);
  c.text(to_string(p.cls));
  c.text(to_string(p.reason));
  c.text(p.detail);
  if (p.cls == BasinClass::kInvalid) {  // no simulation
    c.empty(int(std::size(kSimulationColumns)));
    return c.take();
  }
  c.optional_number(p.cls == BasinClass::kConverged ? std::optional(p.t_final)  // t_converged
                                                    : std::nullopt);
  for (const double v :
       {p.t_final, p.final_error_norm, p.final_speed, p.final_tilt_deg, p.final_depth})
    c.number(v);
  c.integer(p.steps);
  return c.take();
}

BasinPoint basin_point_from_row(std::string_view row, std::size_t parameters) {
  CellReader c(row);
  BasinPoint p;
  p.index = c.index();
  for (double* v : {&p.tilt_x_deg, &p.tilt_y_deg, &p.depth}) *v = c.number();
  for (std::size_t k = 0; k < parameters; ++k) p.values.push_back(c.number());
  p.cls = c.choice<BasinClass>();
  p.reason = c.choice<StopReason>();
  p.detail = c.text();
  if (p.cls == BasinClass::kInvalid) {
    c.skip(int(std::size(kSimulationColumns)));
  } else {
    (void)c.optional_number();  // t_converged: t_final when converged
    for (double* v :
         {&p.t_final, &p.final_error_norm, &p.final_speed, &p.final_tilt_deg, &p.final_depth})
      *v = c.number();
    p.steps = c.integer();
  }
  c.finish();
  return p;
}

Manifest basin_manifest(const BasinSetup& setup, const BasinOptions& o) {
  return point_manifest("basin", setup.base,
                        {{"axes", ranges_text(setup.axes)},
                         {"full_pose", o.full_pose ? "1" : "0"},
                         {"stall_ratio", format_number(o.stall_ratio)},
                         {"boundary_margin", format_number(o.boundary_margin)}},
                        basin_columns(o), basin_size(setup));
}

BasinResult run_basin(const Scenario& base, const BasinOptions& options) {
  const BasinSetup setup = prepare_basin(base, options);
  BasinResult result;
  result.columns = basin_columns(options);
  result.plant = setup.plant;
  result.initial_depth = setup.initial_depth;
  result.axes = setup.axes;
  result.points = run_point_records(
      basin_size(setup), options.run, "basin", basin_manifest(setup, options),
      [&](std::size_t i) { return basin_point(setup, options, i); },
      [](const BasinPoint& p) { return basin_cells(p); },
      [&](std::string_view row) { return basin_point_from_row(row, options.params.size()); },
      result.run);
  for (const BasinPoint& p : result.points) {
    ++result.counts["class"][to_string(p.cls)];
    ++result.counts["reason"][to_string(p.reason)];
  }
  return result;
}

std::string basin_csv(const BasinResult& result) {
  return point_csv(result, basin_cells);
}

}  // namespace slvs::inline analysis
