// Basins of attraction: the closed loop simulated from a grid of initial poses, each start
// classified by where it ends.
//
// Start poses (basin_start_pose). Let (R*, p*) be the system's desired pose (world-from-camera)
// and P_s = p* + d* R* e_z the point where the desired optical axis meets the surface
// (d* = its distance along that axis; an error when the axis misses the surface). The start of
// tilts (tilt_x, tilt_y) in degrees and depth d > 0 is
//   R = R* exp(tilt_x [e_x]x) exp(tilt_y [e_y]x)     (rotations about the camera's x, then y)
//   p = P_s - d R e_z
// so its optical axis passes through P_s at distance d. On a plane facing the desired pose
// the start's tilt to the surface is acos(cos(tilt_x) cos(tilt_y)) and its depth is d.
//
// Grid (basin_size / basin_axes): the Cartesian product of the axes
//   <params...> (options.params, other numeric scenario keys, "KEY=LO:HI:N"),
//   depth (options.depth; default the single value "initial depth": the distance along the
//          scenario's initial optical axis to the surface),
//   tilt_x, tilt_y (default -80..80 deg in 33 steps each),
// row-major in that order (tilt_y varies fastest). Each point builds its own servo system
// when there are params (with_scenario_number in order, as in sweep.hpp), else all points
// share the base system; the desired pose (hence P_s) is that of the point's system.
//
// Plant: the reduced planar model (PlantKind::kPlanar, state = the true plane in the camera
// frame) when the surface is a plane and the task a laser task, unless options.full_pose; the
// full pose otherwise. Both give the same class and times (tests: 49 starts, times within
// 1e-6 s at tight tolerances).
//
// Classes (basin_class), from the simulation's stop reason and its last sample:
//   converged   reason "converged": |s - s*| < simulation.tolerance; t_converged = t_final.
//   spot_lost   reason "spot_lost" (also at t = 0: a start where a spot is not visible), or
//               "integration_failure" with a spot on the validity boundary at the last
//               sample (validity margin < boundary_margin, pixels to the image border or mm
//               of depth): CVODE cannot step across the border because the right-hand side
//               is undefined beyond it, so the step size collapses there instead of the
//               spot_lost event firing; the raw reason column keeps "integration_failure".
//   diverged    reasons "diverged" (non-finite control), "integration_failure" (away from
//               the boundary), "lhat_singular", or a non-finite final error or speed.
//   stalled     reason "time_limit", |e| > tolerance and |v| <= stall_ratio * lambda * |e|
//               (v the applied screw as a 6-vector, m/s and rad/s; lambda the gain there):
//               the command has (nearly) vanished while the error has not - e sits near the
//               null space of L_hat^+, a local minimum of the task (default stall_ratio 1e-3).
//   time_limit  reason "time_limit", still moving.
//   invalid     the point's scenario is rejected (params only; ScenarioError / ServoError),
//               the message in `detail`.
// The raw reason and detail are kept in their own columns.
//
// Output (basin_columns; one row per point in index order, format_number "%.17g"):
//   index, tilt_x_deg, tilt_y_deg, depth, <param keys...>, class, reason, detail,
//   t_converged (empty unless converged), t_final, final_error_norm, final_speed,
//   final_tilt_deg, final_depth, steps.
#pragma once

#include <slvs/model/enum_names.hpp>

#include <optional>
#include <string>
#include <vector>

#include <slvs/analysis/point_analysis.hpp>
#include <slvs/parallel/point_runner.hpp>
#include <slvs/scenario/scenario_key.hpp>
#include <slvs/servo/simulate.hpp>

namespace slvs::inline analysis {

struct BasinOptions {
  ParamRange tilt_x{"tilt_x", -80.0, 80.0, 33};  // degrees
  ParamRange tilt_y{"tilt_y", -80.0, 80.0, 33};  // degrees
  std::optional<ParamRange> depth;               // m; default: the initial depth only
  std::vector<ParamRange> params;                // other numeric scenario keys (grids)
  bool full_pose = false;                        // force the full-pose plant
  double stall_ratio = 1e-3;
  double boundary_margin = 1e-3;  // px / mm: integration failures this close are spot losses
  PointRunOptions run;            // threads, journal, progress (label defaults to "basin")
};

// The class of a start (the header comment); names as in basin.csv.
enum class BasinClass { kConverged, kSpotLost, kDiverged, kStalled, kTimeLimit, kInvalid };
constexpr auto names_of(BasinClass) {
  return names_in_order<BasinClass>(
      {"converged", "spot_lost", "diverged", "stalled", "time_limit", "invalid"});
}

struct BasinPoint {
  std::size_t index = 0;
  double tilt_x_deg = 0.0, tilt_y_deg = 0.0, depth = 0.0;
  std::vector<double> values;             // params, in options.params order
  BasinClass cls = BasinClass::kInvalid;  // see the header comment
  StopReason reason = StopReason::kNone;  // the simulation's stop reason (kNone: invalid)
  std::string detail;                     // the simulation's detail, or the error
  double t_final = 0.0;
  double final_error_norm = 0.0;
  double final_speed = 0.0;  // |v_applied| at the last sample (NaN when not measurable)
  double final_tilt_deg = 0.0, final_depth = 0.0;
  long steps = 0;
};

// What every point shares, prepared once (prepare_basin).
struct BasinSetup {
  Scenario base;
  std::optional<ServoSystem> system;  // the base system (no params); also built with params
  double initial_depth = 0.0;         // along the base scenario's initial optical axis
  PlantKind plant = PlantKind::kPlanar;
  std::vector<ParamRange> axes;   // params..., depth, tilt_x, tilt_y (index order)
  std::vector<ScenarioKey> keys;  // the params' keys, resolved once
};

// Sets the start grid from `slvs basin --grid AXIS=LO:HI:N` texts: AXIS one of tilt_x, tilt_y
// (degrees), depth (m), each at most once. Throws AnalysisError naming the text.
void set_basin_grid(BasinOptions& options, const std::vector<std::string>& grid_texts);

// Checks the options (tilt and depth ranges, depth > 0, keys numeric in `base`, no key twice),
// builds the base system (ServoError / ScenarioError when it cannot run) and the axes.
// Throws AnalysisError for bad options.
BasinSetup prepare_basin(const Scenario& base, const BasinOptions& options);

// The plant used for a system (see the header comment).
PlantKind basin_plant(const ServoSystem& system, bool full_pose);

// Where the desired optical axis meets the surface (throws ServoError if it misses).
Eigen::Vector3d desired_axis_point(const ServoSystem& system);

// The start pose of the header comment.
Pose<double> basin_start_pose(const ServoSystem& system, double tilt_x_deg, double tilt_y_deg,
                              double depth);

// The class of a simulation (samples recorded: the last one gives |v| and lambda); speed gets
// |v_applied| at the last sample.
BasinClass basin_class(const ServoSystem& system, const SimulationResult& simulation,
                       const BasinOptions& options, double& speed);

std::size_t basin_size(const BasinSetup& setup);

// One start, simulated and classified. Never throws for a bad point.
BasinPoint basin_point(const BasinSetup& setup, const BasinOptions& options, std::size_t index);

// The CSV header cells; the cells of a point after its index; the point of a row
// "<index>,<cells>" with `parameters` params (throws std::invalid_argument naming the cell for
// a row basin_cells did not write). basin_cells(basin_point_from_row(r, n)) is r's cells.
std::vector<std::string> basin_columns(const BasinOptions& options);
std::string basin_cells(const BasinPoint& point);
BasinPoint basin_point_from_row(std::string_view row, std::size_t parameters);

Manifest basin_manifest(const BasinSetup& setup, const BasinOptions& options);

// Counts of class and reason.
struct BasinResult : PointResults<BasinPoint> {
  PlantKind plant = PlantKind::kPlanar;
  double initial_depth = 0.0;
  std::vector<ParamRange> axes;
};

// prepare_basin, then every start with run_points (options.run; manifest basin_manifest).
BasinResult run_basin(const Scenario& base, const BasinOptions& options);

// basin.csv: header row and rows, '\n' line ends.
std::string basin_csv(const BasinResult& result);

}  // namespace slvs::inline analysis
