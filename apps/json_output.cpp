#include "json_output.hpp"

#include <cmath>

#include <slvs/scenario/scenario_toml.hpp>

namespace slvs::cli {

using json = nlohmann::ordered_json;

json json_number(double value) {
  return std::isfinite(value) ? json(value) : json(nullptr);
}

json json_vector(const Eigen::VectorXd& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(json_number(v(i)));
  return out;
}

json json_rows(const Eigen::MatrixXd& m) {
  json out = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) out.push_back(json_vector(m.row(r).transpose()));
  return out;
}

namespace {

json optional_vector(const std::optional<Eigen::Vector3d>& v) {
  return v ? json_vector(*v) : json(nullptr);
}

json pose_json(const Pose<double>& pose) {
  return {{"position", json_vector(pose.p)},
          {"rotation_deg", json_vector(so3_log<double>(pose.R) / kDegToRad)}};
}

}  // namespace

json summary_json(const ServoSystem& sys, const SimulationResult& result, PlantKind plant) {
  const SimulationSummary& s = result.summary;
  const Scenario& sc = sys.scenario;
  return {{"converged", s.converged},
          {"reason", to_string(s.reason)},
          {"detail", s.detail},
          {"t_final", json_number(s.t_final)},
          {"final_error_norm", json_number(s.final_error_norm)},
          {"final_position", optional_vector(s.final_position)},
          {"final_rotation_deg", optional_vector(s.final_rotation_deg)},
          {"final_tilt_deg", json_number(s.final_tilt_deg)},
          {"final_depth", json_number(s.final_depth)},
          {"steps", s.steps},
          {"samples", result.samples.size()},
          {"scenario", sc.name},
          {"feature_set", slvs::to_string(sc.task.features)},
          {"feature_names", sys.feature_names},
          {"plant", to_string(plant)},
          {"mode", slvs::to_string(sc.simulation.mode)}};
}

json features_json(const ServoSystem& sys, const Pose<double>& pose, const Evaluation& ev) {
  json j;
  j["scenario"] = sys.scenario.name;
  j["feature_set"] = slvs::to_string(sys.scenario.task.features);
  j["feature_names"] = sys.feature_names;
  j["dimension"] = sys.feature_names.size();
  j["pose"] = pose_json(pose);
  j["desired_pose"] = pose_json(sys.desired_pose);
  j["valid"] = ev.valid;
  if (!ev.valid) j["invalid_reason"] = ev.invalid_reason;
  j["s"] = json_vector(ev.s);
  j["s_star"] = json_vector(sys.s_star);
  j["e"] = json_vector(ev.e);
  j["L"] = json_rows(ev.L);
  j["L_hat"] = json_rows(ev.L_hat);
  j["L_star"] = json_rows(sys.L_star);
  json spots = json::array(), status = json::array();
  for (std::size_t k = 0; k < ev.pixels.size(); ++k) spots.push_back(json_vector(ev.pixels[k]));
  for (const SpotStatus st : ev.statuses) status.push_back(slvs::to_string(st));
  j["spots_px"] = spots;
  j["spot_status"] = status;
  j["v_command"] = json_vector(ev.v_command);
  j["v_applied"] = json_vector(ev.v_applied);
  j["gain"] = json_number(ev.gain);
  j["lhat_conditioning"] = json_number(ev.lhat_conditioning);
  j["tilt_deg"] = json_number(ev.tilt_deg);
  j["depth"] = json_number(ev.depth);
  return j;
}

}  // namespace slvs::cli
