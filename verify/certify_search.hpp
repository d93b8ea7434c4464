// The certifier's search machinery (certify.cpp's phases; internal to verify/): the falsifier,
// the branch-and-bound tree, the parallel evaluation on the workers, the local check by
// bisection and the parameter partition. Compiled with -frounding-math.
#pragma once

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include <slvs/verify/certify.hpp>

namespace slvs::inline verify::certify_detail {

constexpr double kInf = std::numeric_limits<double>::infinity();

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Midpoint strictly inside [lo, hi] (round to nearest; callers are outside rounding guards).
inline double split_point(double lo, double hi) {
  const double m = lo + 0.5 * (hi - lo);
  if (m > lo && m < hi) return m;
  return std::nan("");
}

// Counterexamples by sampling and local search (NLopt COBYLA) over `domain` (search box x
// parameter box): a point with dV/dt >= 0 and V >= floor, or an invalid loop.
struct Falsifier {
  CertificationProblem& problem;
  const CertifyOptions& opt;
  Box domain;  // search box x param box
  double floor = 0.0;
  std::mt19937_64 rng;

  Falsifier(CertificationProblem& p, const CertifyOptions& o, Box d)
      : problem(p), opt(o), domain(std::move(d)), rng(o.seed) {}

  Eigen::VectorXd random_point() {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Eigen::VectorXd z(domain.dim());
    for (int i = 0; i < z.size(); ++i) z(i) = domain.lo(i) + u(rng) * (domain.hi(i) - domain.lo(i));
    return z;
  }

  // Smallest V with (kind == decrease) dV/dt >= 0, V >= floor, or (validity) margin <= 0, from z0.
  long points_evaluated = 0;  // by local_search

  std::optional<Counterexample> local_search(const Eigen::VectorXd& z0, bool decrease,
                                             long evaluations);

  // Random samples of the domain (opt.falsification_samples), then local searches from the most
  // nearly failing ones (opt.falsification_starts each, for dV/dt >= 0 and for validity).
  void run(std::optional<Counterexample>& best_decrease,
           std::optional<Counterexample>& best_validity);
};

// Branch and bound bookkeeping: nodes with their boxes, children and verdicts.
struct Tree {
  struct Node {
    int lower = -1, upper = -1;  // children
    int split_dim = -1;
    double split_value = 0.0;
    BoxVerdict verdict = BoxVerdict::kOutside;
    bool leaf = false;
    int depth = 0;
  };
  int D = 0;
  std::vector<Node> nodes;
  std::vector<double> bounds;  // 2 D per node

  Box box(int i) const {
    Eigen::VectorXd lo(D), hi(D);
    for (int k = 0; k < D; ++k) lo(k) = bounds[2 * D * i + k], hi(k) = bounds[2 * D * i + D + k];
    return Box(lo, hi);
  }
  int add(const Box& b, int depth) {
    nodes.push_back({});
    nodes.back().depth = depth;
    for (int k = 0; k < D; ++k) bounds.push_back(b.lo(k));
    for (int k = 0; k < D; ++k) bounds.push_back(b.hi(k));
    return int(nodes.size()) - 1;
  }
  // Splits node i (its box b) at dimension d; returns the children.
  std::pair<int, int> split(int i, const Box& b, int d, double value) {
    Box lo = b, hi = b;
    lo.hi(d) = value;
    hi.lo(d) = value;
    const int depth = nodes[i].depth + 1;
    const int a = add(lo, depth), c = add(hi, depth);
    nodes[i].lower = a, nodes[i].upper = c;
    nodes[i].split_dim = d, nodes[i].split_value = value;
    return {a, c};
  }
  PartitionTree partition(const Box& root) const {
    PartitionTree t;
    t.root = root;
    std::vector<int> stack{0};
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const Node& n = nodes[i];
      PartitionTree::Node out;
      if (n.lower < 0) {
        out.verdict = n.verdict;
      } else {
        out.split_dim = n.split_dim;
        out.split_value = n.split_value;
        stack.push_back(n.upper);
        stack.push_back(n.lower);
      }
      t.preorder.push_back(out);
    }
    return t;
  }
};

// Calls work(problem, k) for k = 0 .. count - 1, in parallel on the workers (the problem and its

// Calls work(problem, k) for k = 0 .. count - 1, in parallel on the workers (the problem and its
// clones, one per thread; dynamic schedule), or in order on the first one.
void for_each_on_workers(const std::vector<CertificationProblem*>& workers, int count,
                         const std::function<void(CertificationProblem&, int)>& work);

// Replays the splits of `cells` (a tree over the parameters) under node `at` of `tree`, whose
// parameters start at dimension n; returns the new leaves in preorder.
std::vector<int> graft(Tree& tree, int at, const Tree& cells, int n);

// Chooses the dimension to split: the largest hint among splittable dimensions, else the widest
// relative to the root. -1 when none can be split.
int choose_split(const Box& b, const Box& root, const Eigen::VectorXd& hint, double min_rel,
                 int dims = -1);

// Proves (b) on region = H x P by bisection. Returns false when the budget ends first.
// The local check on `region` (depth first), `batch` boxes at a time from the top of the stack,
// evaluated in parallel on the workers (the problem and its clones) and decided in order.
// With level_set (lyapunov_is_local_quadratic), boxes with V > eps (by a fraction `safety` of
// the enclosure's width) are outside leaves.
bool prove_local(const std::vector<CertificationProblem*>& workers, const Box& region,
                 const Tree& cells, int batch, long max_boxes, bool level_set, double eps,
                 double safety, int split_dims, const std::function<bool()>& out_of_time,
                 Tree& tree, long& evaluated);

// The parameter partition (CertifyOptions::parameter_probes): probe boxes, small boxes of
// states in B where the shell is proved with the parameters at the centre of P; cells of P,
// bisected breadth-first while the shell over (probe, cell) loses more than a fraction of the
// decrease margin dV/dt(probe centre, cell centre). Returns the cells as a tree over P.
Tree partition_parameters(const std::vector<CertificationProblem*>& workers, const Box& B,
                          const Box& P, double c, const CertifyOptions& opt,
                          const std::function<bool()>& out_of_time);

// True when b touches the state faces (the first n dimensions) of root.
bool touches_boundary(const Box& b, const Box& root, int n);

}  // namespace slvs::inline verify::certify_detail
