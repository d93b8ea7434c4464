// A simulated trajectory as CSV (the `trajectory.csv` of `slvs simulate`, docs/cli.md).
//
// One header row, then one row per sample. Columns, in order (N spots or object points):
//   t                              s
//   px py pz                       camera position, world frame, m        (full-pose plant)
//   rx ry rz                       camera rotation vector, degrees        (full-pose plant)
//   alpha beta gamma               true plane Z = alpha X + beta Y + gamma in the camera frame
//                                  (planar surfaces)
//   s_<name> ...                   features, names from ServoSystem::feature_names
//   e_<name> ...                   error s - s*
//   v_vx v_vy v_vz v_wx v_wy v_wz  applied screw (camera frame, m/s and rad/s)
//   u1 v1 ... uN vN                true pixels of the spots / points
//   status1 ... statusN            to_string(SpotStatus)
//   tilt_deg depth                 optical axis vs surface normal (deg), depth along it (m)
// A cell is empty when the value does not exist: no pose (planar plant), no plane (other
// surfaces), no features/error/screw (a sample where a spot is lost), no pixel (a spot that
// misses the surface, is parallel to it or behind the camera). Numbers use 17 significant
// digits ("%.17g"); non-finite values are written nan, inf, -inf.
#pragma once

#include <string>
#include <vector>

#include <slvs/servo/simulate.hpp>

namespace slvs::inline servo {

// "%.17g", with nan / inf / -inf for non-finite values.
std::string format_number(double value);

// The header cells, in column order.
std::vector<std::string> trajectory_csv_columns(const ServoSystem& system);

// Header row and one row per sample, '\n' line ends. The plant (full pose or planar) is taken
// from the result: a full-pose run has result.summary.final_position.
std::string trajectory_csv(const ServoSystem& system, const SimulationResult& result);

}  // namespace slvs::inline servo
