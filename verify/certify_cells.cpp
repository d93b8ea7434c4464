// Cell-wise certificates (certify_cells.hpp).
#include <slvs/verify/certify_cells.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>

#include <Eigen/Eigenvalues>
#ifdef _OPENMP
#include <omp.h>
#endif

#include <slvs/parallel/analysis_error.hpp>
#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/verify/certify_json.hpp>

namespace slvs::inline verify {
namespace {

using certificate_parts::json;

struct Node {
  std::vector<ServoParameterRange> box;
  int depth = 0;
  int split_dim = -1;
  double split_value = 0.0;
  int lower = -1, upper = -1;  // children
  int cell = -1;               // index into cells when a leaf
};

// The parameter whose move across the cell changes df/dx at x_d the most, relative to its norm.
int split_dimension(const ServoIntervalModel& model, const std::vector<ServoParameterRange>& box,
                    std::string& why) {
  const int m = int(box.size());
  Eigen::VectorXd pc(m);
  for (int j = 0; j < m; ++j) pc(j) = 0.5 * (box[j].lower + box[j].upper);
  const Eigen::Vector3d xd = model.desired_plane();
  const ServoPoint centre = model.evaluate(xd, pc, true);
  const double scale = centre.defined ? centre.jac_f.leftCols(3).norm() : 1.0;
  int best = 0;
  double best_spread = -1.0;
  for (int j = 0; j < m; ++j) {
    Eigen::VectorXd lo = pc, hi = pc;
    lo(j) = box[j].lower;
    hi(j) = box[j].upper;
    const ServoPoint a = model.evaluate(xd, lo, true), b = model.evaluate(xd, hi, true);
    // An undefined end point: split there first.
    const double spread = a.defined && b.defined
                              ? (a.jac_f.leftCols(3) - b.jac_f.leftCols(3)).norm() / scale
                              : std::numeric_limits<double>::infinity();
    if (spread > best_spread) best_spread = spread, best = j;
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s%s %.3g", why.empty() ? "" : ", ",
                  servo_parameter_key(box[j].parameter), spread);
    why += buf;
  }
  why = "relative change of df/dx across the cell: " + why;
  return best;
}

std::string box_text(const std::vector<ServoParameterRange>& box) {
  std::string s;
  for (const auto& r : box) {
    char buf[120];
    std::snprintf(buf, sizeof buf, "%s%s [%.6g, %.6g]", s.empty() ? "" : ", ",
                  servo_parameter_key(r.parameter), r.lower, r.upper);
    s += buf;
  }
  return s;
}

}  // namespace

std::size_t centre_cell(const CellsCertificate& cert) {
  for (std::size_t k = 0; k < cert.cells.size(); ++k) {
    bool inside = true;
    for (std::size_t j = 0; j < cert.parameters.size(); ++j) {
      const double mid = 0.5 * (cert.parameters[j].lower + cert.parameters[j].upper);
      inside = inside && cert.cells[k].parameters[j].lower <= mid &&
               mid <= cert.cells[k].parameters[j].upper;
    }
    if (inside) return k;
  }
  return 0;
}

double level_fraction_of(const ServoCertificate& cell) {
  const CertifyResult& r = cell.result;
  if (r.verdict != CertifyVerdict::kCertified) return 0.0;
  return std::isfinite(r.falsification_bound) && r.falsification_bound > 0.0
             ? r.level / r.falsification_bound
             : 0.0;
}

CellsCertificate certify_servo_cells(const Scenario& scenario,
                                     const std::vector<ServoParameterRange>& parameters,
                                     const CellCertifyOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  // Each cell is first tried with `attempt`: at the fraction of its own bound, refused at once
  // when its parameter partition reaches the cell search's cap.
  ServoCertifyOptions attempt = options.servo;
  attempt.certify.level_fraction = options.fraction;
  attempt.certify.max_parameter_cells =
      std::min(attempt.certify.max_parameter_cells, options.max_parameter_cells_per_cell);
  attempt.certify.refuse_at_parameter_cap = true;
  // --level (exclusive with the fraction), --cell-fraction and the budgets.
  check_certify_options(attempt.certify);
  if (options.max_cells < 1) throw AnalysisError("--cells: must be >= 1");
  if (options.max_depth < 0) throw AnalysisError("--cell-depth: must be >= 0");
  if (options.servo.kind != CandidateKind::kQuadratic)
    throw AnalysisError("--cells: only the quadratic candidate is certified cell-wise");
  std::vector<ServoParameter> keys;
  for (const auto& r : parameters) keys.push_back(r.parameter);
  const ServoIntervalModel model(scenario, keys);
  if (!model.taught())
    throw ServoError("task.desired: cells need s* taught (the equilibrium x_d for every p)");

  CellsCertificate out;
  out.scenario_toml = scenario_to_toml(scenario);
  out.parameters = parameters;
  out.fraction = options.fraction;
  out.verdict = CertifyVerdict::kCertified;

  const int m = int(parameters.size());
  if (options.initial_depth < 0 || options.initial_depth > options.max_depth)
    throw AnalysisError("--cell-grid: the initial splits must be within --cell-depth");
  std::vector<Node> nodes{Node{parameters}};
  int reserved = 1;  // leaves the tree will have: done plus pending
  const long grid_cells = 1L << std::min(options.initial_depth, 30);
  if (grid_cells > options.max_cells)
    throw AnalysisError("--cells: fewer than the initial grid's " + std::to_string(grid_cells) +
                        " cells");
  const int threads = options.servo.certify.threads > 0 ? options.servo.certify.threads
#ifdef _OPENMP
                                                        : omp_get_max_threads();
#else
                                                        : 1;
#endif
  // Certifies the cells `ids` with `o`: one cell per thread when there are enough of them (each
  // on one thread), else one after another on every thread. With a work budget the result does
  // not depend on which.
  auto certify_all = [&](const std::vector<int>& ids, ServoCertifyOptions o) {
    std::vector<ServoCertificate> certs(ids.size());
    const bool across = int(ids.size()) >= threads && threads > 1;
    if (across) o.certify.threads = 1;
    std::exception_ptr error;
#ifdef _OPENMP
#pragma omp parallel for num_threads(across ? threads : 1) schedule(dynamic, 1)
#endif
    for (int i = 0; i < int(ids.size()); ++i) {
      try {
        certs[i] = certify_servo(scenario, nodes[ids[i]].box, o);
      } catch (...) {
#ifdef _OPENMP
#pragma omp critical(slvs_cells_error)
#endif
        if (!error) error = std::current_exception();
      }
    }
    if (error) std::rethrow_exception(error);
    for (const ServoCertificate& c : certs) {
      ++out.cells_tried;
      out.work += c.result.stats.work;
    }
    return certs;
  };

  // Breadth-first, a generation of cells at a time; the decisions are taken in the
  // generation's order, so the tree does not depend on the threads.
  std::vector<int> generation{0};
  while (!generation.empty() && out.verdict == CertifyVerdict::kCertified) {
    std::vector<int> to_certify;
    for (const int id : generation)
      if (nodes[id].depth >= options.initial_depth) to_certify.push_back(id);
    std::vector<ServoCertificate> certs = certify_all(to_certify, attempt);
    std::vector<int> next, leaves, fallbacks;
    std::size_t done = 0;
    for (const int id : generation) {
      const bool presplit = nodes[id].depth < options.initial_depth;
      ServoCertificate* cert = presplit ? nullptr : &certs[done++];
      const bool at_target = cert && cert->result.verdict == CertifyVerdict::kCertified;
      const bool can_split =
          presplit || (nodes[id].depth < options.max_depth && reserved < options.max_cells);
      if (at_target) {
        nodes[id].cell = int(out.cells.size());
        out.cells.push_back(std::move(*cert));
        leaves.push_back(id);
        continue;
      }
      if (!can_split) {
        fallbacks.push_back(id);
        continue;
      }
      // The initial grid halves every parameter in turn; later splits follow df/dx. (The
      // cell's own partition is no guide: at the target box it split v0 down to 0.08 px, where
      // halving fx or u0 changes df/dx 2 to 4 times more.)
      std::string why = "the initial grid";
      const int k = presplit ? nodes[id].depth % m
                             : (why.clear(), split_dimension(model, nodes[id].box, why));
      const double mid = 0.5 * (nodes[id].box[k].lower + nodes[id].box[k].upper);
      Node lower{nodes[id].box, nodes[id].depth + 1}, upper = lower;
      lower.box[k].upper = mid;
      upper.box[k].lower = mid;
      nodes[id].split_dim = k;
      nodes[id].split_value = mid;
      nodes[id].lower = int(nodes.size());
      nodes.push_back(std::move(lower));
      nodes[id].upper = int(nodes.size());
      nodes.push_back(std::move(upper));
      next.push_back(nodes[id].lower);
      next.push_back(nodes[id].upper);
      ++reserved;
      if (options.progress && cert)
        options.progress(
            "cell " + box_text(nodes[id].box) + ": " + to_string(cert->result.verdict) + " at " +
            std::to_string(options.fraction) + " of its bound (" + cert->result.detail +
            "); split " + servo_parameter_key(nodes[id].box[k].parameter) + " (" + why + ")");
    }
    // Cells that may not be split further: the ordinary certification (the largest level of
    // the ladder, the partition's own cap).
    std::vector<ServoCertificate> kept = certify_all(fallbacks, options.servo);
    for (std::size_t i = 0; i < fallbacks.size(); ++i) {
      if (kept[i].result.verdict != CertifyVerdict::kCertified &&
          out.verdict == CertifyVerdict::kCertified) {
        out.verdict = CertifyVerdict::kFailed;
        out.detail = "the cell " + box_text(nodes[fallbacks[i]].box) +
                     " was not certified: " + kept[i].result.detail;
      }
      nodes[fallbacks[i]].cell = int(out.cells.size());
      out.cells.push_back(std::move(kept[i]));
      leaves.push_back(fallbacks[i]);
    }
    if (options.progress)
      for (const int id : leaves) {
        const ServoCertificate& c = out.cells[nodes[id].cell];
        options.progress("cell " + box_text(nodes[id].box) + ": " + to_string(c.result.verdict) +
                         ", c = " + std::to_string(c.result.level) + " = " +
                         std::to_string(level_fraction_of(c)) + " of its bound " +
                         std::to_string(c.result.falsification_bound));
      }
    generation = std::move(next);
  }
  if (out.verdict != CertifyVerdict::kCertified) {
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  }
  // The tree in preorder, the cells renumbered in that order.
  std::vector<ServoCertificate> ordered;
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const Node& n = nodes[stack.back()];
    stack.pop_back();
    out.tree.push_back({n.split_dim, n.split_value});
    if (n.split_dim < 0) {
      ordered.push_back(std::move(out.cells[n.cell]));
    } else {
      stack.push_back(n.upper);
      stack.push_back(n.lower);
    }
  }
  out.cells = std::move(ordered);
  double worst = 1.0;
  for (const ServoCertificate& c : out.cells) worst = std::min(worst, level_fraction_of(c));
  out.detail = std::to_string(out.cells.size()) + " cells, each certified at " +
               (worst >= options.fraction ? std::to_string(options.fraction)
                                          : "at least " + std::to_string(worst)) +
               " of its falsification bound";
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

// ---- certificate.json -------------------------------------------------------------------------

namespace {

// The largest t with {d' P_ref d <= t} inside every cell's {d' P_k d <= c_k}: t = min_k c_k /
// lambda_max(P_ref^-1/2 P_k P_ref^-1/2). Informational (the checker does not read it).
double common_level(const std::vector<ServoCertificate>& cells, const Eigen::Matrix3d& P_ref) {
  const Eigen::Matrix3d Li =
      Eigen::LLT<Eigen::Matrix3d>(P_ref).matrixL().solve(Eigen::Matrix3d::Identity());
  double t = std::numeric_limits<double>::infinity();
  for (const ServoCertificate& c : cells) {
    const Eigen::Matrix3d M = Li * c.candidate.P * Li.transpose();
    const double lmax = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(M).eigenvalues().maxCoeff();
    t = std::min(t, c.result.level / lmax);
  }
  return t;
}

}  // namespace

std::string cells_certificate_json(const CellsCertificate& cert) {
  json out;
  out["format"] = "slvs-cell-certificate-1";
  out["verdict"] = to_string(cert.verdict);
  out["detail"] = cert.detail;
  out["claim"] =
      "For every parameter p of the box and every cell containing p: every start x of the "
      "cell's shell root with V_cell(x) <= c_cell converges to the desired plane under the "
      "reduced planar closed loop, every spot staying visible. Each cell's own certificate "
      "states its V, c and box.";
  out["scenario_toml"] = cert.scenario_toml;
  json params = json::array();
  for (const auto& p : cert.parameters)
    params.push_back(
        {{"key", servo_parameter_key(p.parameter)}, {"lower", p.lower}, {"upper", p.upper}});
  out["parameters"] = params;
  out["fraction"] = cert.fraction;
  json tree = json::array();
  for (const CellTreeNode& n : cert.tree)
    tree.push_back(n.split_dim < 0 ? json("cell") : json::array({n.split_dim, n.split_value}));
  out["cell_tree"] = tree;
  json cells = json::array();
  double worst = 1.0, volume = 0.0, weighted = 0.0;
  long confirmed = 0;
  double total_volume = 1.0;
  for (const auto& p : cert.parameters) total_volume *= std::max(p.upper - p.lower, 0.0);
  for (const ServoCertificate& c : cert.cells) {
    cells.push_back(json::parse(certificate_json(c)));
    const double f = level_fraction_of(c);
    worst = std::min(worst, f);
    double v = 1.0;
    for (const auto& p : c.parameters) v *= std::max(p.upper - p.lower, 0.0);
    volume += v;
    weighted += v * f;
    if (std::isfinite(c.confirmed_bound)) ++confirmed;
  }
  out["cells"] = cells;
  json summary;
  summary["cells"] = cert.cells.size();
  summary["cells_tried"] = cert.cells_tried;
  summary["min_fraction"] = cert.cells.empty() ? 0.0 : worst;
  summary["mean_fraction"] = volume > 0.0 ? weighted / volume : 0.0;
  summary["cells_with_confirmed_bound"] = confirmed;
  summary["parameter_volume"] = total_volume;
  if (cert.verdict == CertifyVerdict::kCertified && !cert.cells.empty()) {
    const std::size_t ref = centre_cell(cert);
    const ServoCertificate& r = cert.cells[ref];
    const double t = common_level(cert.cells, r.candidate.P);
    summary["centre_cell"] = ref;
    summary["common_level_in_centre_cell_V"] = t;
    summary["common_volume_fraction"] = std::pow(t / r.result.level, 1.5);
  }
  summary["work"] = cert.work;
  out["summary"] = summary;
  return out.dump(1) + "\n";
}

}  // namespace slvs::inline verify
