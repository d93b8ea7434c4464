// The certifier's local check, parameter partition and tree helpers (certify_search.hpp).
// Compiled with -frounding-math.
#include <slvs/verify/certify_search.hpp>

#include <algorithm>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace slvs::inline verify::certify_detail {

void for_each_on_workers(const std::vector<CertificationProblem*>& workers, int count,
                         const std::function<void(CertificationProblem&, int)>& work) {
#ifdef _OPENMP
  if (workers.size() > 1) {
#pragma omp parallel for num_threads(int(workers.size())) schedule(dynamic, 1)
    for (int k = 0; k < count; ++k) work(*workers[omp_get_thread_num()], k);
    return;
  }
#endif
  for (int k = 0; k < count; ++k) work(*workers[0], k);
}

std::vector<int> graft(Tree& tree, int at, const Tree& cells, int n) {
  std::vector<int> leaves;
  std::vector<std::pair<int, int>> stack{{at, 0}};
  while (!stack.empty()) {
    const auto [t, k] = stack.back();
    stack.pop_back();
    const Tree::Node& cell = cells.nodes[k];
    if (cell.lower < 0) {
      leaves.push_back(t);
      continue;
    }
    const auto [a, b] = tree.split(t, tree.box(t), n + cell.split_dim, cell.split_value);
    stack.push_back({b, cell.upper});
    stack.push_back({a, cell.lower});
  }
  return leaves;
}

int choose_split(const Box& b, const Box& root, const Eigen::VectorXd& hint, double min_rel,
                 int dims) {
  int best = -1;
  double best_score = 0.0;
  auto splittable = [&](int k) {
    if (dims >= 0 && k >= dims) return false;
    const double w = b.hi(k) - b.lo(k), W = root.hi(k) - root.lo(k);
    return W > 0.0 && w > min_rel * W && std::isfinite(split_point(b.lo(k), b.hi(k)));
  };
  if (hint.size() == b.dim()) {
    for (int k = 0; k < b.dim(); ++k)
      if (splittable(k) && std::isfinite(hint(k)) && hint(k) > best_score)
        best = k, best_score = hint(k);
  }
  if (best >= 0) return best;
  for (int k = 0; k < b.dim(); ++k) {
    if (!splittable(k)) continue;
    const double rel = (b.hi(k) - b.lo(k)) / (root.hi(k) - root.lo(k));
    if (rel > best_score) best = k, best_score = rel;
  }
  return best;
}

bool prove_local(const std::vector<CertificationProblem*>& workers, const Box& region,
                 const Tree& cells, int batch, long max_boxes, bool level_set, double eps,
                 double safety, int split_dims, const std::function<bool()>& out_of_time,
                 Tree& tree, long& evaluated) {
  tree = Tree{};
  tree.D = region.dim();
  tree.add(region, 0);
  std::vector<int> stack = graft(tree, 0, cells, region.dim() - cells.D), ids;
  std::reverse(stack.begin(), stack.end());  // the first cell on top
  std::vector<CertificationProblem::Local> local;
  std::vector<char> outside;
  while (!stack.empty()) {
    if (out_of_time()) return false;
    ids.clear();
    while (!stack.empty() && int(ids.size()) < std::max(1, batch)) {
      ids.push_back(stack.back());
      stack.pop_back();
    }
    local.assign(ids.size(), {});
    outside.assign(ids.size(), 0);
    auto evaluate = [&](CertificationProblem& pb, int k) {
      const Box b = tree.box(ids[k]);
      if (level_set) {
        const Interval V = pb.lyapunov(b);
        if (V.lower() - safety * (V.upper() - V.lower()) > eps) {
          outside[k] = 1;
          return;
        }
      }
      local[k] = pb.local(b);
    };
    for_each_on_workers(workers, int(ids.size()), evaluate);
    std::vector<int> pushed;
    for (int k = 0; k < int(ids.size()); ++k) {
      const int i = ids[k];
      const Box b = tree.box(i);
      if (outside[k]) {
        tree.nodes[i].verdict = BoxVerdict::kOutside;
        continue;
      }
      const CertificationProblem::Local& l = local[k];
      ++evaluated;
      if (l.defined && l.valid && l.negative_definite) {
        tree.nodes[i].verdict = BoxVerdict::kLocal;
        continue;
      }
      if (long(tree.nodes.size()) + 2 > max_boxes) return false;
      // The states first; the parameters when the states cannot be split further.
      int d = choose_split(b, region, l.hint, split_dims >= 0 ? 1.0 / 512 : 1e-4, split_dims);
      if (d < 0 && split_dims >= 0) d = choose_split(b, region, l.hint, 1e-4);
      if (d < 0) return false;
      const auto [a, c] = tree.split(i, b, d, split_point(b.lo(d), b.hi(d)));
      pushed.push_back(c);
      pushed.push_back(a);
    }
    // Children of the batch's first box end on top, as one box at a time would leave them.
    for (int k = int(pushed.size()) - 2; k >= 0; k -= 2) {
      stack.push_back(pushed[k]);      // c
      stack.push_back(pushed[k + 1]);  // a
    }
  }
  return true;
}

Tree partition_parameters(const std::vector<CertificationProblem*>& workers, const Box& B,
                          const Box& P, double c, const CertifyOptions& opt,
                          const std::function<bool()>& out_of_time) {
  const int n = B.dim(), m = P.dim();
  const double s = opt.safety;
  Tree cells;
  cells.D = m;
  cells.add(P, 0);
  if (m == 0 || opt.parameter_probes <= 0) return cells;
  CertificationProblem& problem = *workers[0];
  auto proved_within = [&](const CertificationProblem::Shell& sh, double target) {
    const double w = sh.Vdot.upper() - sh.Vdot.lower();
    return sh.defined && sh.valid && sh.Vdot.upper() + s * w <= target;
  };
  auto probe_box = [&](const Eigen::VectorXd& x, const Box& cell) {
    Eigen::VectorXd lo(n + m), hi(n + m);
    for (int i = 0; i < n; ++i) {
      const double h = (B.hi(i) - B.lo(i)) / 256.0;
      lo(i) = x(i) - h, hi(i) = x(i) + h;
    }
    lo.tail(m) = cell.lo, hi.tail(m) = cell.hi;
    return Box(lo, hi);
  };
  auto at = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& p) {
    Eigen::VectorXd z(n + m);
    z << x, p;
    return z;
  };
  // Probes: states with V in [c/20, c], valid and decreasing at the centre of P, whose box
  // keeps 3/4 of the margin with the parameters at that centre (so the states do not decide).
  std::vector<Eigen::VectorXd> probes;
  {
    std::mt19937_64 rng(opt.seed + 101);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const Box centre(P.mid(), P.mid());
    for (int tries = 0; tries < 50 * opt.parameter_probes &&
                        int(probes.size()) < opt.parameter_probes && !out_of_time();
         ++tries) {
      Eigen::VectorXd x(n);
      for (int i = 0; i < n; ++i) x(i) = B.lo(i) + u(rng) * (B.hi(i) - B.lo(i));
      const CertificationProblem::Point pt = problem.point(at(x, P.mid()));
      if (!pt.defined || pt.margin <= 0.0 || !(pt.Vdot < 0.0) || pt.V < c / 20 || pt.V > c)
        continue;
      if (proved_within(problem.shell(probe_box(x, centre)), 0.75 * pt.Vdot)) probes.push_back(x);
    }
  }
  if (probes.empty()) return cells;
  // And the local check's test on a small box around x* (the centre of the inner boxes).
  const Box local_probe = problem.inner_box(1e-4 * c);
  // Breadth-first: a batch of cells, every (cell, probe) in parallel, decided in order.
  std::vector<int> pending{0};
  const int np = int(probes.size());
  while (!pending.empty() && !out_of_time()) {
    const std::vector<int> now = std::move(pending);
    pending.clear();
    struct Result {
      bool fine = true;
      Eigen::VectorXd hint;
    };
    // Probe-major order: the first probe of every cell comes first, so that each cell's
    // parameter-only work (a problem may cache it) is done once, not by two threads at a time.
    const int nc = int(now.size());
    std::vector<Result> results(nc * (np + 1));
    auto evaluate = [&](CertificationProblem& pb, int k) {
      const Box cell = cells.box(now[k % nc]);
      if (k / nc == np) {  // the local probe
        const Box z = Box::concat(local_probe, cell);
        const CertificationProblem::Local l = pb.local(z);
        results[k].fine = l.defined && l.valid && l.negative_definite;
        // (no hint: where the local test fails, the parameters are split by width)
        return;
      }
      const Eigen::VectorXd& x = probes[k / nc];
      const CertificationProblem::Point pt = pb.point(at(x, cell.mid()));
      if (!pt.defined || !(pt.Vdot < 0.0)) return;  // left to the branch and bound
      const CertificationProblem::Shell sh = pb.shell(probe_box(x, cell));
      results[k].fine = proved_within(sh, (1.0 - opt.probe_loss) * pt.Vdot);
      if (!results[k].fine && sh.hint.size() == n + m) results[k].hint = sh.hint.tail(m);
    };
    for_each_on_workers(workers, int(results.size()), evaluate);
    for (int j = 0; j < int(now.size()); ++j) {
      Eigen::VectorXd hint = Eigen::VectorXd::Zero(m);
      bool fine = true;
      for (int q = 0; q <= np; ++q) {
        const Result& r = results[q * nc + j];
        fine = fine && r.fine;
        if (r.hint.size() == m) hint += r.hint;
      }
      if (fine || long(cells.nodes.size()) + 2 > opt.max_parameter_cells * 2) continue;
      const Box cell = cells.box(now[j]);
      const int d = choose_split(cell, P, hint, 1.0 / 1024.0);
      if (d < 0) continue;
      const auto [a, b] = cells.split(now[j], cell, d, split_point(cell.lo(d), cell.hi(d)));
      pending.push_back(a);
      pending.push_back(b);
    }
  }
  return cells;
}

bool touches_boundary(const Box& b, const Box& root, int n) {
  for (int k = 0; k < n; ++k)
    if (b.lo(k) <= root.lo(k) || b.hi(k) >= root.hi(k)) return true;
  return false;
}

}  // namespace slvs::inline verify::certify_detail
