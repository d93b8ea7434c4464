// Certified regions of attraction by branch and bound over boxes (docs/certify.md).
//
// The mathematical contract. A problem gives an ODE dx/dt = f(x; p) (x in R^n, p in a box P of
// R^m), a candidate V(x; p) >= 0, and interval enclosures of both over boxes of z = (x, p). With
// B a box of states (the root), c > eps > 0 the levels, H a box of states (the local region) and
// P_loc a symmetric positive definite matrix, certify() proves, for every p in P:
//   (a) every leaf of a binary partition of B x P is
//         outside   V > c on the leaf,
//         inner     V < eps on the leaf, whose states lie in H,
//         decrease  dV/dt < 0 and the loop valid on the leaf (and V > eps there, or its states
//                   lie in H);
//       every leaf touching the boundary of B (in x) is outside;
//   (b) on H x P the loop is valid and sym(P_loc J) is negative definite, J = df/dx (interval
//       Jacobian, Gershgorin, Rohn's bound or interval Cholesky on a partition of H x P); when
//       V is that quadratic about an x* common to every p (lyapunov_is_local_quadratic), only on
//       the leaves that meet {V <= eps} (the others are outside leaves), and eps may reach c;
//   (c) for each p an equilibrium x*(p) lies in H (exactly, by construction, or by Krawczyk).
// Then every trajectory from S_c(p) = {x in B : V(x; p) <= c} stays in S_c(p) and converges to
// x*(p) (exponentially, eventually): S_c is forward invariant (V decreases on V = c, exceeds c on
// the boundary of B), V decreases at a rate bounded away from 0 until V < eps, from where the
// trajectory stays in {V <= eps} within H, where W = (x - x*)' P_loc (x - x*) decreases
// (dW/dt = 2 (x - x*)' P_loc J_avg (x - x*) < 0, J_avg the mean of J on the segment from x*, which
// lies in the box H). With the level set rule W = V, {V <= eps} is convex, holds x* and lies in
// H, so the segment lies in it: V decreases on all of {V <= eps}, and when eps >= c the local
// check alone proves {V <= c} (the shell's leaves in H are then inner whatever their V).
//
// The search. Falsification first; then the parameter partition (CertifyOptions::
// parameter_probes): cells of P at the top of both trees, below which only the states are split
// (unless a state box cannot be split further). Then: multi-start local searches (NLopt COBYLA,
// seeded) for the smallest V among points with dV/dt >= 0 (V >= a floor) and among invalid points;
// the smaller bounds c from above. Then eps (largest with (b) provable, by bisection; with the
// level set rule grown by factors of 4 from 1e-4 c while proved), then the branch and bound,
// best-first in the lower bound of V, with a level that only decreases: starting below the
// falsification bound, it is cut below any counterexample met at a box centre (refined by a local
// search) and below the V bound of any box that cannot be split further; when the time budget ends,
// the pending boxes become outside leaves under c = their smallest V bound. The result is a
// certificate for the level reached. By default (ladder) fixed levels, fractions of the starting
// level, are tried first in ascending order (each one a full branch and bound in which any cut
// refuses the level), then the starting level with cuts; the largest certified level is the result.
// With a fixed level, any cut refuses the level instead.
//
// Safety: the certifier asks its enclosures to clear each test by a fraction `safety` of their
// width, so that an independent re-evaluation (check_certificate.hpp) with other rounding and
// evaluation order passes too.
#pragma once

#include <slvs/model/enum_names.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include <slvs/verify/interval.hpp>

namespace slvs::inline verify {

struct Box {
  Eigen::VectorXd lo, hi;
  Box() = default;
  Box(Eigen::VectorXd l, Eigen::VectorXd h);
  int dim() const { return int(lo.size()); }
  Interval operator[](int i) const { return Interval(lo(i), hi(i)); }
  Eigen::VectorXd mid() const;
  Eigen::VectorXd width() const { return hi - lo; }
  bool contains(const Box& inner) const;
  bool contains(const Eigen::VectorXd& z) const;
  IntervalVector intervals() const;
  IntervalVector intervals(int first, int count) const;
  static Box concat(const Box& a, const Box& b);
  Box head(int n) const;
  Box tail(int m) const;
};

enum class BoxVerdict : std::uint8_t { kOutside, kInner, kDecrease, kLocal };
constexpr auto names_of(BoxVerdict) {
  return names_in_order<BoxVerdict>({"outside", "inner", "decrease", "local"});
}

// A binary partition of `root` in preorder: an internal node splits dimension `split_dim` at
// `split_value` (lower child first); a leaf (split_dim < 0) carries its verdict.
struct PartitionTree {
  struct Node {
    int split_dim = -1;
    double split_value = 0.0;
    BoxVerdict verdict = BoxVerdict::kOutside;
  };
  Box root;
  std::vector<Node> preorder;
  struct Leaf {
    Box box;
    BoxVerdict verdict;
  };
  // Rebuilds the leaves from the root; throws std::invalid_argument on a malformed tree (a split
  // value outside its box, a truncated or overlong sequence).
  std::vector<Leaf> leaves() const;
  long count(BoxVerdict verdict) const;
};

// How the equilibrium x*(p) of a problem is known: exact (given), by_construction (taught s*:
// the desired state for every p), krawczyk (an interval Newton proof).
enum class EquilibriumProof { kExact, kByConstruction, kKrawczyk };
constexpr auto names_of(EquilibriumProof) {
  return names_in_order<EquilibriumProof>({"exact", "by_construction", "krawczyk"});
}

// What a certification problem provides. z = (x, p), x first (n states, m parameters).
class CertificationProblem {
 public:
  virtual ~CertificationProblem() = default;
  virtual int state_dim() const = 0;
  virtual int param_dim() const = 0;
  virtual Box param_box() const = 0;
  // Where falsification searches (states).
  virtual Box search_box() const = 0;
  // A box of states expected to hold {V <= c} (the boundary rule enforces it).
  virtual Box level_box(double c) const = 0;
  // A box of states holding {V <= eps} with room to spare: the local region H.
  virtual Box inner_box(double eps) const = 0;
  // Enclosure of V over a box of z.
  virtual Interval lyapunov(const Box& z) = 0;
  // Whether V depends on the parameters (else boxes are split in the states only when V alone
  // decides, e.g. at the boundary of the root box).
  virtual bool lyapunov_depends_on_parameters() const { return true; }
  struct Shell {
    bool defined = false;
    bool valid = false;
    Interval V, Vdot;
    Eigen::VectorXd hint;  // per dimension: contribution to what failed (for splitting)
  };
  virtual Shell shell(const Box& z) = 0;
  // Whether V is the local check's quadratic W = (x - x*)' P_loc (x - x*) about an equilibrium
  // x* that is the same for every p. Then (b) need only hold on {V <= eps}, which is convex and
  // holds x*: boxes of H x P with V > eps are outside leaves of the local partition, and eps may
  // reach c (the local check alone then proves {V <= eps}).
  virtual bool lyapunov_is_local_quadratic() const { return false; }
  struct Local {
    bool defined = false;
    bool valid = false;
    bool negative_definite = false;
    Eigen::VectorXd hint;
  };
  // sym(P_loc J) negative definite over the box, loop valid.
  virtual Local local(const Box& z) = 0;
  struct Point {
    bool defined = false;
    double V = 0.0, Vdot = 0.0;
    double margin = 0.0;  // > 0 iff valid
  };
  virtual Point point(const Eigen::VectorXd& z) = 0;
  struct Equilibrium {
    bool proved = false;
    EquilibriumProof method = EquilibriumProof::kExact;
    std::string detail;
    Box box;  // states: holds x*(p) for every p
  };
  // An equilibrium for every p of `region`'s parameters, inside its states.
  virtual Equilibrium equilibrium(const Box& region) = 0;
  // An independent copy for another thread (lyapunov and shell are then called concurrently on
  // the copies), or nullptr: the branch and bound then runs on one thread.
  virtual std::unique_ptr<CertificationProblem> clone() const { return nullptr; }
};

struct CertifyOptions {
  std::optional<double> level;  // certify this c (refused if anything fails); else the largest
  // Certify c = level_fraction * the falsification bound (0 < f <= 1; refused if anything
  // fails, like a fixed level); without a counterexample, that fraction of the largest level
  // whose box stays in the search box. Exclusive with `level`.
  std::optional<double> level_fraction;
  std::optional<double> eps;  // inner level; else the largest that (b) accepts
  double budget_seconds = 60.0;
  // > 0: a work budget instead of the time budget (which is then ignored): the boxes the local
  // check and the branch and bound may evaluate, and the points of the local searches that
  // refine a counterexample met at a box centre (each counted as a box), summed over every
  // phase and rung. The result,
  // and so the certificate, then depends only on the inputs (the same at any thread count, on
  // any machine); the eps growth predicts each try's work instead of its time. Not counted: the
  // falsification (seeded, fixed size), the parameter partition (bounded by
  // max_parameter_cells), and the rung at c = eps of the level set rule, where V alone decides
  // (bounded by max_boxes), so stats.work may exceed the budget by that rung.
  long work_budget = 0;
  double level_margin = 1e-2;        // start this far (relatively) below the falsification bound
  double min_relative_width = 1e-6;  // boxes are not split below this fraction of the root
  long max_boxes = 20'000'000;
  long max_local_boxes = 20'000'000;
  double safety = 0.02;
  int falsification_samples = 3000;
  int falsification_starts = 24;
  long falsification_evaluations = 300;  // per local search
  double falsification_floor = 1e-9;     // V >= floor * V-scale of the search box
  unsigned seed = 1;
  double max_level = 0.0;  // > 0: never start above it
  // Without a fixed level: fixed levels 0.1, 0.2, 0.3, 0.45, 0.6, 0.75, 0.9 of the starting
  // level while they are certified, then the starting level with cuts; the largest wins.
  bool ladder = true;
  // The branch and bound pops `batch` boxes at a time, encloses V and dV/dt on them in
  // parallel (threads; 0: OpenMP's default; problems without clone() use one), then decides
  // them in order. The result depends on batch, never on threads.
  int threads = 1;
  int batch = 32;
  // The parameter partition, before the local check: `parameter_probes` small boxes of states
  // in the level box (V in [c/20, c], the decrease proved there with the parameters at the
  // centre of P) and cells of P, bisected (breadth-first, where the probes' hints point) while
  // the shell's enclosure over some (probe, cell) loses more than `probe_loss` of the decrease
  // dV/dt at the probe's centre, up to `max_parameter_cells`. Both partitions (local and shell)
  // start from these cells: the parameters need a width that does not depend on how close the
  // states are to x*, and split at the top they are split once, not in every state subtree.
  // 0 probes: one cell.
  int parameter_probes = 16;
  double probe_loss = 0.7;
  long max_parameter_cells = 4096;
  // Refuse, before the local check, when the partition reaches max_parameter_cells (the
  // cell-wise search then splits the box instead: certify_cells.hpp).
  bool refuse_at_parameter_cap = false;
  // Whether the local check may split the parameters below the cells (it does anyway where a
  // state box cannot be split further). Split there, each
  // state subtree splits them again, and a problem's parameter-only work is redone for every
  // new parameter box. The shell's branch and bound splits them where its hints say so.
  bool split_parameters_in_cells = false;
  // Progress lines (the phase, the level, boxes, elapsed seconds), about every 5 s of the
  // branch and bound and at each phase; none when empty.
  std::function<void(const std::string&)> progress;
};

// Where a counterexample fails: decrease (dV/dt >= 0) or validity (the loop is invalid there).
enum class CounterexampleKind { kDecrease, kValidity };
constexpr auto names_of(CounterexampleKind) {
  return names_in_order<CounterexampleKind>({"decrease", "validity"});
}

struct Counterexample {
  CounterexampleKind kind = CounterexampleKind::kDecrease;
  Eigen::VectorXd z;
  double V = 0.0, Vdot = 0.0, margin = 0.0;
};

struct CertifyStats {
  long shell_boxes = 0;  // boxes evaluated by the branch and bound
  long local_boxes = 0;
  long leaves = 0, outside = 0, inner = 0, decrease = 0, local = 0;
  long level_cuts = 0;
  double seconds_falsification = 0.0, seconds_local = 0.0, seconds_branch_and_bound = 0.0;
  double seconds_total = 0.0;
  long parameter_cells = 1;  // leaves of the parameter partition
  double seconds_parameter_partition = 0.0;
  bool timed_out = false;  // the budget (time or work) ended a phase
  long work = 0;           // local and shell boxes and search points, every phase and rung
  long search_points = 0;  // points of the local searches after counterexamples at box centres
  long work_budget = 0;    // CertifyOptions::work_budget (0: a time budget)
  int max_depth = 0;
  int threads = 1, batch = 1;  // of the branch and bound
};

// How a certification ended: certified; refused (a fixed level that failed); failed.
enum class CertifyVerdict { kCertified, kRefused, kFailed };
constexpr auto names_of(CertifyVerdict) {
  return names_in_order<CertifyVerdict>({"certified", "refused", "failed"});
}

struct CertifyResult {
  CertifyVerdict verdict = CertifyVerdict::kFailed;
  std::string detail;
  double level = 0.0;  // c
  double eps = 0.0;
  double initial_level = 0.0;                   // where the branch and bound started
  double falsification_bound = 0.0;             // smallest V of a counterexample (inf when none)
  std::vector<Counterexample> counterexamples;  // the falsification's best of each kind, and cuts
  PartitionTree shell;                          // over B x P
  PartitionTree local;                          // over H x P
  CertificationProblem::Equilibrium equilibrium;
  CertifyStats stats;
};

// Checks the options a user sets: budget_seconds positive and finite (--budget), work_budget >= 0
// (--max-boxes), threads >= 0 (--threads), level and eps, when set, positive and finite (--level,
// --eps). Throws AnalysisError naming the command-line option. certify() calls it first.
void check_certify_options(const CertifyOptions& options);

CertifyResult certify(CertificationProblem& problem, const CertifyOptions& options = {});

// ---- helpers shared by problems ----------------------------------------------------------------

// V = (x - x*)' P (x - x*) over a box of z (states first) and its derivative along f, from the
// enclosures of f and its Jacobian J (n x (n + m)) over the box and of f at the centre z_c:
// V natural and centred; dV/dt = 2 (x - x*)' P f natural, and centred
// g(z_c) + grad g(Z) (Z - z_c) with grad_x g = 2 P f + 2 J_x' P (x - x*), grad_p g = 2 J_p' P (x -
// x*).
struct QuadraticEnclosure {
  Interval V, Vdot;
  Eigen::VectorXd hint;  // |d(dV/dt)/dz_i| w_i
};
Interval quadratic_form(const Eigen::MatrixXd& P, const Eigen::VectorXd& center, const Box& z);
QuadraticEnclosure quadratic_enclosure(const Eigen::MatrixXd& P, const Eigen::VectorXd& center,
                                       const Box& z, const IntervalVector& f,
                                       const IntervalMatrix& J, const IntervalVector& f_center,
                                       const Eigen::VectorXd& z_center);

// Every symmetric matrix with entries in M (symmetric interval matrix) is positive definite with
// smallest eigenvalue > safety * its scale: Gershgorin discs, else the midpoint-radius bound
// lambda_min(A) >= lambda_min(Mc) - |R|_F (Mc the midpoint, R the radius matrix; Mc - |R|_F I
// checked by interval Cholesky), else the interval Cholesky algorithm on M itself (Alefeld &
// Mayer: if it runs with positive pivots, every symmetric member is PD).
bool certainly_positive_definite(const IntervalMatrix& M, double safety = 0.0);

// The symmetric interval matrix -(P J + J' P) / 2 (J square).
IntervalMatrix negated_symmetric_part(const Eigen::MatrixXd& P, const IntervalMatrix& J);

// A generic problem: dx/dt = f(x; p) given by a functor template
//   template <class T> Eigen::Matrix<T, -1, 1> operator()(const Eigen::Matrix<T, -1, 1>& x,
//                                                         const Eigen::Matrix<T, -1, 1>& p) const
// (T = double, Interval, and an autodiff of Interval for the Jacobian), the quadratic candidate
// V = (x - center)' P (x - center), the same P for the local check. No validity condition
// (every point is valid). The equilibrium is `center`, proved exactly when f([center]; P) = [0],
// else by Krawczyk.
class VectorFieldProblem : public CertificationProblem {
 public:
  using BoxField = std::function<IntervalVector(const IntervalVector& x, const IntervalVector& p)>;
  using BoxJacobian =
      std::function<IntervalMatrix(const IntervalVector& x, const IntervalVector& p)>;
  using PointField =
      std::function<Eigen::VectorXd(const Eigen::VectorXd& x, const Eigen::VectorXd& p)>;

  VectorFieldProblem(Box search, Box parameters, Eigen::MatrixXd P, Eigen::VectorXd center,
                     BoxField f, BoxJacobian J, PointField f_point);

  template <class F>
  static std::unique_ptr<VectorFieldProblem> make(F field, Box search, Box parameters,
                                                  Eigen::MatrixXd P, Eigen::VectorXd center) {
    using ADI = Eigen::AutoDiffScalar<Eigen::Matrix<Interval, Eigen::Dynamic, 1>>;
    BoxField f = [field](const IntervalVector& x, const IntervalVector& p) -> IntervalVector {
      return field(x, p);
    };
    BoxJacobian J = [field](const IntervalVector& x, const IntervalVector& p) -> IntervalMatrix {
      const int n = int(x.size()), m = int(p.size());
      Eigen::Matrix<ADI, Eigen::Dynamic, 1> xa(n), pa(m);
      for (int i = 0; i < n; ++i) xa(i) = ADI(x(i), n + m, i);
      for (int j = 0; j < m; ++j) pa(j) = ADI(p(j), n + m, n + j);
      const Eigen::Matrix<ADI, Eigen::Dynamic, 1> fa = field(xa, pa);
      IntervalMatrix out(fa.size(), n + m);
      for (int i = 0; i < fa.size(); ++i)
        for (int k = 0; k < n + m; ++k)
          out(i, k) = fa(i).derivatives().size() > k ? fa(i).derivatives()(k) : Interval(0.0);
      return out;
    };
    PointField fp = [field](const Eigen::VectorXd& x, const Eigen::VectorXd& p) -> Eigen::VectorXd {
      return field(x, p);
    };
    return std::make_unique<VectorFieldProblem>(std::move(search), std::move(parameters),
                                                std::move(P), std::move(center), std::move(f),
                                                std::move(J), std::move(fp));
  }

  int state_dim() const override { return int(center_.size()); }
  bool lyapunov_depends_on_parameters() const override { return false; }
  int param_dim() const override { return params_.dim(); }
  Box param_box() const override { return params_; }
  Box search_box() const override { return search_; }
  Box level_box(double c) const override;
  Box inner_box(double eps) const override;
  Interval lyapunov(const Box& z) override;
  Shell shell(const Box& z) override;
  Local local(const Box& z) override;
  Point point(const Eigen::VectorXd& z) override;
  Equilibrium equilibrium(const Box& region) override;
  std::unique_ptr<CertificationProblem> clone() const override {
    return std::make_unique<VectorFieldProblem>(*this);
  }

 private:
  Box search_, params_;
  Eigen::MatrixXd P_;
  Eigen::VectorXd center_;
  BoxField f_;
  BoxJacobian J_;
  PointField fp_;
};

// Bounding box of the ellipsoid {(x - center)' P (x - center) <= c}, each half-width scaled.
Box ellipsoid_box(const Eigen::MatrixXd& P, const Eigen::VectorXd& center, double c,
                  double scale = 1.0);

// Krawczyk's test for a zero of f(.; p) in X for every p in the box: with Y = J(x~)^-1 (double)
// K = x~ - Y f(x~; P) + (I - Y J(X; P)) (X - x~) inside the interior of X proves a unique zero in X
// for each p. f_box(x, p) and jac_box(x, p) (n x n, the state part) are enclosures.
bool krawczyk(
    const std::function<IntervalVector(const IntervalVector&, const IntervalVector&)>& f_box,
    const std::function<IntervalMatrix(const IntervalVector&, const IntervalVector&)>& jac_box,
    const Eigen::MatrixXd& jacobian_at_center, const Box& X, const Box& P);

}  // namespace slvs::inline verify
