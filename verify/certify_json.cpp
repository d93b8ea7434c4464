// Shared parts of certificate.json (certify_json.hpp).
#include <slvs/verify/certify_json.hpp>

#include <cmath>

namespace slvs::inline verify::certificate_parts {

json vec(const Eigen::VectorXd& v) {
  json a = json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

json mat(const Eigen::MatrixXd& M) {
  json a = json::array();
  for (int i = 0; i < M.rows(); ++i) a.push_back(vec(M.row(i).transpose()));
  return a;
}

json box(const Box& b) {
  return {{"lower", vec(b.lo)}, {"upper", vec(b.hi)}};
}

json tree(const PartitionTree& t) {
  json nodes = json::array(), boxes = json::array();
  for (const auto& n : t.preorder) {
    if (n.split_dim >= 0)
      nodes.push_back(json::array({n.split_dim, n.split_value}));
    else
      nodes.push_back(to_string(n.verdict));
  }
  for (const auto& leaf : t.leaves())
    boxes.push_back(json::array({to_string(leaf.verdict), vec(leaf.box.lo), vec(leaf.box.hi)}));
  return {{"root", box(t.root)}, {"tree", nodes}, {"boxes", boxes}};
}

void put_head(json& out, const CertifyResult& r) {
  out["format"] = "slvs-certificate-1";
  out["verdict"] = to_string(r.verdict);
  out["detail"] = r.detail;
}

void put_result(json& out, const CertifyResult& r) {
  json cex = json::array();
  for (const auto& c : r.counterexamples)
    cex.push_back({{"kind", to_string(c.kind)},
                   {"z", vec(c.z)},
                   {"V", c.V},
                   {"Vdot", c.Vdot},
                   {"margin", c.margin}});
  out["level"] = r.level;
  out["eps"] = r.eps;
  out["initial_level"] = r.initial_level;
  out["falsification_bound"] =
      std::isfinite(r.falsification_bound) ? json(r.falsification_bound) : json(nullptr);
  out["counterexamples"] = cex;
  out["equilibrium"] = {{"method", to_string(r.equilibrium.method)},
                        {"detail", r.equilibrium.detail},
                        {"box", r.equilibrium.box.dim() ? box(r.equilibrium.box) : json(nullptr)}};
  out["shell"] = r.shell.preorder.empty() ? json(nullptr) : tree(r.shell);
  out["local"] = r.local.preorder.empty() ? json(nullptr) : tree(r.local);
  out["stats"] = {
      {"shell_boxes_evaluated", r.stats.shell_boxes},
      {"local_boxes_evaluated", r.stats.local_boxes},
      {"work", r.stats.work},
      {"search_points", r.stats.search_points},
      {"work_budget", r.stats.work_budget > 0 ? json(r.stats.work_budget) : json(nullptr)},
      {"leaves", r.stats.leaves},
      {"outside", r.stats.outside},
      {"inner", r.stats.inner},
      {"decrease", r.stats.decrease},
      {"local", r.stats.local},
      {"parameter_cells", r.stats.parameter_cells},
      {"level_cuts", r.stats.level_cuts},
      {"max_depth", r.stats.max_depth},
      {"budget_ended", r.stats.timed_out},
      {"batch", r.stats.batch}};
}

json run_record(const CertifyResult& r, double seconds) {
  return {{"threads", r.stats.threads},
          {"seconds_falsification", r.stats.seconds_falsification},
          {"seconds_parameter_partition", r.stats.seconds_parameter_partition},
          {"seconds_local", r.stats.seconds_local},
          {"seconds_branch_and_bound", r.stats.seconds_branch_and_bound},
          {"seconds_total", seconds}};
}

}  // namespace slvs::inline verify::certificate_parts
