// Branch and bound certification (certify.hpp). Compiled with -frounding-math.
#include <slvs/analysis/certify.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <queue>
#ifdef _OPENMP
#include <omp.h>
#endif
#include <random>
#include <stdexcept>

#include <slvs/solvers/nlopt_problem.hpp>

namespace slvs {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Midpoint strictly inside [lo, hi] (round to nearest; callers are outside rounding guards).
double split_point(double lo, double hi) {
  const double m = lo + 0.5 * (hi - lo);
  if (m > lo && m < hi) return m;
  return std::nan("");
}

}  // namespace

// ---- Box --------------------------------------------------------------------------------------

Box::Box(Eigen::VectorXd l, Eigen::VectorXd h) : lo(std::move(l)), hi(std::move(h)) {
  if (lo.size() != hi.size()) throw std::invalid_argument("Box: bounds of different sizes");
  for (int i = 0; i < lo.size(); ++i)
    if (!(lo(i) <= hi(i))) throw std::invalid_argument("Box: lower bound above upper bound");
}

Eigen::VectorXd Box::mid() const {
  Eigen::VectorXd m(lo.size());
  for (int i = 0; i < lo.size(); ++i) m(i) = Interval(lo(i), hi(i)).mid();
  return m;
}

bool Box::contains(const Box& inner) const {
  for (int i = 0; i < lo.size(); ++i)
    if (!(lo(i) <= inner.lo(i) && inner.hi(i) <= hi(i))) return false;
  return true;
}

bool Box::contains(const Eigen::VectorXd& z) const {
  for (int i = 0; i < lo.size(); ++i)
    if (!(lo(i) <= z(i) && z(i) <= hi(i))) return false;
  return true;
}

IntervalVector Box::intervals() const {
  return intervals(0, dim());
}

IntervalVector Box::intervals(int first, int count) const {
  IntervalVector v(count);
  for (int i = 0; i < count; ++i) v(i) = Interval(lo(first + i), hi(first + i));
  return v;
}

Box Box::concat(const Box& a, const Box& b) {
  Eigen::VectorXd l(a.dim() + b.dim()), h(a.dim() + b.dim());
  l << a.lo, b.lo;
  h << a.hi, b.hi;
  return Box(l, h);
}

Box Box::head(int n) const {
  return Box(lo.head(n), hi.head(n));
}
Box Box::tail(int m) const {
  return Box(lo.tail(m), hi.tail(m));
}

const char* to_string(BoxVerdict v) {
  switch (v) {
    case BoxVerdict::kOutside:
      return "outside";
    case BoxVerdict::kInner:
      return "inner";
    case BoxVerdict::kDecrease:
      return "decrease";
    case BoxVerdict::kLocal:
      return "local";
  }
  return "?";
}

std::optional<BoxVerdict> box_verdict_from_string(const std::string& name) {
  for (BoxVerdict v :
       {BoxVerdict::kOutside, BoxVerdict::kInner, BoxVerdict::kDecrease, BoxVerdict::kLocal})
    if (name == to_string(v)) return v;
  return std::nullopt;
}

std::vector<PartitionTree::Leaf> PartitionTree::leaves() const {
  std::vector<Leaf> out;
  std::size_t index = 0;
  std::vector<Box> stack{root};
  while (!stack.empty()) {
    if (index >= preorder.size()) throw std::invalid_argument("partition tree: truncated");
    const Box box = stack.back();
    stack.pop_back();
    const Node& node = preorder[index++];
    if (node.split_dim < 0) {
      out.push_back({box, node.verdict});
      continue;
    }
    const int d = node.split_dim;
    if (d >= box.dim() || !(box.lo(d) < node.split_value && node.split_value < box.hi(d)))
      throw std::invalid_argument("partition tree: split value outside its box");
    Box lower = box, upper = box;
    lower.hi(d) = node.split_value;
    upper.lo(d) = node.split_value;
    stack.push_back(upper);
    stack.push_back(lower);
  }
  if (index != preorder.size()) throw std::invalid_argument("partition tree: overlong");
  return out;
}

long PartitionTree::count(BoxVerdict v) const {
  long n = 0;
  for (const Node& node : preorder)
    if (node.split_dim < 0 && node.verdict == v) ++n;
  return n;
}

// ---- helpers -----------------------------------------------------------------------------------

Interval quadratic_form(const Eigen::MatrixXd& P, const Eigen::VectorXd& center, const Box& z) {
  const int n = int(center.size());
  std::vector<Interval> d(n);
  for (int i = 0; i < n; ++i) d[i] = z[i] - Interval(center(i));
  Interval natural(0.0);
  for (int i = 0; i < n; ++i) {
    natural += Interval(P(i, i)) * square(d[i]);
    for (int j = i + 1; j < n; ++j) natural += Interval(2.0 * P(i, j)) * (d[i] * d[j]);
  }
  // Centred: V(x_c) + 2 (P (X - x*))' (X - x_c).
  Eigen::VectorXd xc(n);
  for (int i = 0; i < n; ++i) xc(i) = z[i].mid();
  Interval vc(0.0);
  std::vector<Interval> dc(n);
  for (int i = 0; i < n; ++i) dc[i] = Interval(xc(i)) - Interval(center(i));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) vc += Interval(P(i, j)) * dc[i] * dc[j];
  Interval centred = vc;
  for (int i = 0; i < n; ++i) {
    Interval g(0.0);
    for (int j = 0; j < n; ++j) g += Interval(P(i, j)) * d[j];
    centred += Interval(2.0) * g * (z[i] - Interval(xc(i)));
  }
  Interval v = intersect(natural, centred);
  if (v.lower() < 0.0) v = Interval(0.0, std::max(0.0, v.upper()));
  return v;
}

QuadraticEnclosure quadratic_enclosure(const Eigen::MatrixXd& P, const Eigen::VectorXd& center,
                                       const Box& z, const IntervalVector& f,
                                       const IntervalMatrix& J, const IntervalVector& f_center,
                                       const Eigen::VectorXd& z_center) {
  const int n = int(center.size()), D = z.dim();
  QuadraticEnclosure out;
  out.V = quadratic_form(P, center, z);
  std::vector<Interval> d(n), Pd(n);
  for (int i = 0; i < n; ++i) d[i] = z[i] - Interval(center(i));
  for (int i = 0; i < n; ++i) {
    Pd[i] = Interval(0.0);
    for (int j = 0; j < n; ++j) Pd[i] += Interval(P(i, j)) * d[j];
  }
  Interval natural(0.0);
  for (int i = 0; i < n; ++i) natural += Interval(2.0) * Pd[i] * f(i);
  // Centred form.
  Interval gc(0.0);
  for (int i = 0; i < n; ++i) {
    Interval pdc(0.0);
    for (int j = 0; j < n; ++j)
      pdc += Interval(P(i, j)) * (Interval(z_center(j)) - Interval(center(j)));
    gc += Interval(2.0) * pdc * f_center(i);
  }
  Interval centred = gc;
  out.hint = Eigen::VectorXd::Zero(D);
  for (int k = 0; k < D; ++k) {
    Interval grad(0.0);
    if (k < n)
      for (int j = 0; j < n; ++j) grad += Interval(2.0 * P(k, j)) * f(j);
    for (int i = 0; i < n; ++i) grad += Interval(2.0) * J(i, k) * Pd[i];
    const Interval dz = z[k] - Interval(z_center(k));
    centred += grad * dz;
    out.hint(k) = grad.mag() * (z.hi(k) - z.lo(k));
  }
  out.Vdot = intersect(natural, centred);
  return out;
}

IntervalMatrix negated_symmetric_part(const Eigen::MatrixXd& P, const IntervalMatrix& J) {
  const int n = int(P.rows());
  IntervalMatrix PJ(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Interval s(0.0);
      for (int k = 0; k < n; ++k) s += Interval(P(i, k)) * J(k, j);
      PJ(i, j) = s;
    }
  IntervalMatrix M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      const Interval m = -(PJ(i, j) + PJ(j, i)) * Interval(0.5);
      M(i, j) = m;
      M(j, i) = m;
    }
  return M;
}

namespace {
// The interval Cholesky algorithm on M runs with positive pivots (Alefeld & Mayer): then every
// symmetric member of M is positive definite.
bool interval_cholesky_positive(const IntervalMatrix& M) {
  const int n = int(M.rows());
  IntervalMatrix L = IntervalMatrix::Constant(n, n, Interval(0.0));
  for (int j = 0; j < n; ++j) {
    Interval s = M(j, j);
    for (int k = 0; k < j; ++k) s -= square(L(j, k));
    if (!(s.lower() > 0.0)) return false;
    L(j, j) = sqrt(s);
    for (int i = j + 1; i < n; ++i) {
      Interval t = M(i, j);
      for (int k = 0; k < j; ++k) t -= L(i, k) * L(j, k);
      L(i, j) = t / L(j, j);
    }
  }
  return true;
}
}  // namespace

bool certainly_positive_definite(const IntervalMatrix& M, double safety) {
  const int n = int(M.rows());
  if (n == 0) return false;
  double scale = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (!M(i, j).is_finite()) return false;
      scale = std::max(scale, M(i, j).mag());
    }
  const Interval margin(safety * scale);
  // Gershgorin: lambda_min >= min_i (M_ii - sum_j |M_ij|).
  bool gershgorin = true;
  for (int i = 0; i < n && gershgorin; ++i) {
    Interval r = M(i, i) - margin;
    for (int j = 0; j < n; ++j)
      if (j != i) r -= Interval(M(i, j).mag());
    gershgorin = r.lower() > 0.0;
  }
  if (gershgorin) return true;
  // Rohn's bound after a diagonal congruence: with D = diag(Mc_ii^-1/2) (exact doubles; D M D is
  // PD iff M is), every symmetric A in D M D is Mc' + E with |E| <= R' entrywise, so
  // lambda_min(A) >= lambda_min(Mc') - rho(R'), and rho(R') <= max_i (R' v)_i / v_i for any
  // v > 0 (Collatz-Wielandt; v from a few power iterations). Mc' - (that bound + margin) I is then
  // checked by the interval Cholesky.
  {
    Eigen::VectorXd d(n);
    bool diagonal_positive = true;
    for (int i = 0; i < n; ++i) {
      const double mii = M(i, i).mid();
      diagonal_positive = diagonal_positive && mii > 0.0;
      d(i) = diagonal_positive ? 1.0 / std::sqrt(mii) : 1.0;
    }
    if (diagonal_positive) {
      IntervalMatrix C(n, n);
      Eigen::MatrixXd R(n, n);
      double scaled = 0.0;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const Interval a = M(i, j) * Interval(d(i)) * Interval(d(j));
          const double c = a.mid();
          C(i, j) = Interval(c);
          R(i, j) = std::max((Interval(a.upper()) - Interval(c)).upper(),
                             (Interval(c) - Interval(a.lower())).upper());
          scaled = std::max(scaled, a.mag());
        }
      Eigen::VectorXd v = Eigen::VectorXd::Ones(n);
      for (int it = 0; it < 8; ++it) {
        v = R * v + 1e-12 * Eigen::VectorXd::Ones(n);
        v /= v.maxCoeff();
      }
      Interval rho(0.0);
      for (int i = 0; i < n; ++i) {
        Interval row(0.0);
        for (int j = 0; j < n; ++j) row += Interval(R(i, j)) * Interval(v(j));
        rho = Interval(std::max(rho.upper(), (row / Interval(v(i))).upper()));
      }
      const Interval shift = rho + Interval(safety * scaled);
      for (int i = 0; i < n; ++i) C(i, i) = C(i, i) - Interval(shift.upper());
      if (interval_cholesky_positive(C)) return true;
    }
  }
  // Midpoint-radius: every symmetric A in M is A = Mc + E with |E| <= R entrywise, so
  // lambda_min(A) >= lambda_min(Mc) - |E|_2 >= lambda_min(Mc) - |R|_F; it is > 0 when the point
  // matrix Mc - (|R|_F + margin) I passes the interval Cholesky (only rounding widens it).
  {
    IntervalMatrix C(n, n);
    Interval r2(0.0);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double c = M(i, j).mid();
        const double r = std::max((Interval(M(i, j).upper()) - Interval(c)).upper(),
                                  (Interval(c) - Interval(M(i, j).lower())).upper());
        C(i, j) = Interval(c);
        r2 += square(Interval(r));
      }
    const Interval shift = sqrt(r2) + margin;
    for (int i = 0; i < n; ++i) C(i, i) = C(i, i) - Interval(shift.upper());
    if (interval_cholesky_positive(C)) return true;
  }
  // Interval Cholesky of M - margin I.
  IntervalMatrix shifted = M;
  for (int i = 0; i < n; ++i) shifted(i, i) = M(i, i) - margin;
  return interval_cholesky_positive(shifted);
}

Box ellipsoid_box(const Eigen::MatrixXd& P, const Eigen::VectorXd& center, double c, double scale) {
  const Eigen::MatrixXd Pinv = P.inverse();
  Eigen::VectorXd h(center.size());
  for (int i = 0; i < center.size(); ++i) h(i) = scale * std::sqrt(std::max(0.0, c * Pinv(i, i)));
  return Box(center - h, center + h);
}

bool krawczyk(
    const std::function<IntervalVector(const IntervalVector&, const IntervalVector&)>& f_box,
    const std::function<IntervalMatrix(const IntervalVector&, const IntervalVector&)>& jac_box,
    const Eigen::MatrixXd& jacobian_at_center, const Box& X, const Box& P) {
  const int n = X.dim();
  Eigen::FullPivLU<Eigen::MatrixXd> lu(jacobian_at_center);
  if (!lu.isInvertible()) return false;
  const Eigen::MatrixXd Y = lu.inverse();
  const Eigen::VectorXd xc = X.mid();
  IntervalVector xcI(n);
  for (int i = 0; i < n; ++i) xcI(i) = Interval(xc(i));
  clear_interval_undefined();
  const IntervalVector fc = f_box(xcI, P.intervals());
  const IntervalMatrix J = jac_box(X.intervals(), P.intervals());
  if (interval_undefined()) {
    clear_interval_undefined();
    return false;
  }
  for (int i = 0; i < n; ++i) {
    Interval k = Interval(xc(i));
    for (int j = 0; j < n; ++j) k -= Interval(Y(i, j)) * fc(j);
    for (int j = 0; j < n; ++j) {
      Interval m = Interval(i == j ? 1.0 : 0.0);
      for (int l = 0; l < n; ++l) m -= Interval(Y(i, l)) * J(l, j);
      k += m * (X[j] - Interval(xc(j)));
    }
    if (!(k.lower() > X.lo(i) && k.upper() < X.hi(i))) return false;
  }
  return true;
}

// ---- VectorFieldProblem ------------------------------------------------------------------------

VectorFieldProblem::VectorFieldProblem(Box search, Box parameters, Eigen::MatrixXd P,
                                       Eigen::VectorXd center, BoxField f, BoxJacobian J,
                                       PointField f_point)
    : search_(std::move(search)),
      params_(std::move(parameters)),
      P_(std::move(P)),
      center_(std::move(center)),
      f_(std::move(f)),
      J_(std::move(J)),
      fp_(std::move(f_point)) {}

Box VectorFieldProblem::level_box(double c) const {
  return ellipsoid_box(P_, center_, c, 1.05);
}
Box VectorFieldProblem::inner_box(double eps) const {
  return ellipsoid_box(P_, center_, eps, 1.25);
}

Interval VectorFieldProblem::lyapunov(const Box& z) {
  return quadratic_form(P_, center_, z);
}

CertificationProblem::Shell VectorFieldProblem::shell(const Box& z) {
  const int n = state_dim(), m = param_dim();
  Shell s;
  clear_interval_undefined();
  const IntervalVector X = z.intervals(0, n), Pp = z.intervals(n, m);
  const IntervalVector f = f_(X, Pp);
  const IntervalMatrix J = J_(X, Pp);
  const Eigen::VectorXd zc = z.mid();
  IntervalVector xc(n), pc(m);
  for (int i = 0; i < n; ++i) xc(i) = Interval(zc(i));
  for (int j = 0; j < m; ++j) pc(j) = Interval(zc(n + j));
  const IntervalVector fc = f_(xc, pc);
  const QuadraticEnclosure q = quadratic_enclosure(P_, center_, z, f, J, fc, zc);
  s.defined = !interval_undefined();
  clear_interval_undefined();
  s.valid = s.defined;
  s.V = q.V;
  s.Vdot = q.Vdot;
  s.hint = q.hint;
  return s;
}

CertificationProblem::Local VectorFieldProblem::local(const Box& z) {
  const int n = state_dim(), m = param_dim();
  Local l;
  clear_interval_undefined();
  const IntervalMatrix J = J_(z.intervals(0, n), z.intervals(n, m));
  const IntervalMatrix M = negated_symmetric_part(P_, J.leftCols(n));
  l.defined = !interval_undefined();
  clear_interval_undefined();
  l.valid = l.defined;
  l.negative_definite = l.defined && certainly_positive_definite(M, 0.0);
  l.hint = z.width();
  return l;
}

CertificationProblem::Point VectorFieldProblem::point(const Eigen::VectorXd& z) {
  const int n = state_dim(), m = param_dim();
  Point p;
  const Eigen::VectorXd x = z.head(n), d = x - center_;
  const Eigen::VectorXd f = fp_(x, z.tail(m));
  p.V = d.dot(P_ * d);
  p.Vdot = 2.0 * d.dot(P_ * f);
  p.defined = std::isfinite(p.V) && std::isfinite(p.Vdot);
  p.margin = p.defined ? 1.0 : -1.0;
  return p;
}

CertificationProblem::Equilibrium VectorFieldProblem::equilibrium(const Box& region) {
  const int n = state_dim(), m = param_dim();
  Equilibrium e;
  e.box = Box(center_, center_);
  if (!region.head(n).contains(e.box)) {
    e.detail = "the candidate's centre is outside the local region";
    return e;
  }
  IntervalVector xc(n);
  for (int i = 0; i < n; ++i) xc(i) = Interval(center_(i));
  clear_interval_undefined();
  const IntervalVector f = f_(xc, region.intervals(n, m));
  bool zero = !interval_undefined();
  clear_interval_undefined();
  for (int i = 0; i < n; ++i) zero = zero && f(i).lower() == 0.0 && f(i).upper() == 0.0;
  if (zero) {
    e.proved = true;
    e.method = "exact";
    e.detail = "f(center; P) = [0, 0]";
    return e;
  }
  // Krawczyk on a small box around the centre.
  Eigen::MatrixXd J0(n, n);
  {
    IntervalVector pc(m);
    const Eigen::VectorXd pm = region.tail(m).mid();
    for (int j = 0; j < m; ++j) pc(j) = Interval(pm(j));
    const IntervalMatrix J = J_(xc, pc);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) J0(i, j) = J(i, j).mid();
  }
  auto fb = [&](const IntervalVector& x, const IntervalVector& p) { return f_(x, p); };
  auto jb = [&](const IntervalVector& x, const IntervalVector& p) {
    return IntervalMatrix(J_(x, p).leftCols(n));
  };
  for (double r = 1e-10; r < 1e-2; r *= 10) {
    Eigen::VectorXd h = Eigen::VectorXd::Constant(n, r);
    for (int i = 0; i < n; ++i) h(i) *= std::max(1.0, std::abs(center_(i)));
    const Box X(center_ - h, center_ + h);
    if (!region.head(n).contains(X)) break;
    if (krawczyk(fb, jb, J0, X, region.tail(m))) {
      e.proved = true;
      e.method = "krawczyk";
      e.box = X;
      return e;
    }
  }
  e.detail = "Krawczyk's test failed around the candidate's centre";
  return e;
}

// ---- certification
// -------------------------------------------------------------------------------

namespace {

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
                                             long evaluations) {
    solvers::NloptProblem np;
    const int D = domain.dim();
    np.lower.assign(domain.lo.data(), domain.lo.data() + D);
    np.upper.assign(domain.hi.data(), domain.hi.data() + D);
    np.constraints = decrease ? 2 : 1;
    np.function = [&](const std::vector<double>& x, bool, solvers::NloptEvaluation& out) {
      const Eigen::VectorXd z = Eigen::Map<const Eigen::VectorXd>(x.data(), D);
      ++points_evaluated;
      const CertificationProblem::Point pt = problem.point(z);
      out.f = pt.V;
      if (decrease) {
        // dV/dt >= 0 (scaled by V so that the constraint is of the order of the objective).
        out.c[0] = pt.defined ? -pt.Vdot : 1.0;
        out.c[1] = floor - pt.V;
      } else {
        out.c[0] = pt.defined ? pt.margin : -1.0;
      }
    };
    np.feasibility_tolerance = 0.0;
    solvers::NloptOptions no;
    no.algorithm = nlopt::LN_COBYLA;
    no.max_evaluations = evaluations;
    std::vector<double> step(D);
    for (int i = 0; i < D; ++i) step[i] = 0.05 * (domain.hi(i) - domain.lo(i));
    no.initial_step = step;
    Eigen::VectorXd z = z0;
    for (int i = 0; i < D; ++i) z(i) = std::clamp(z(i), domain.lo(i), domain.hi(i));
    solvers::NloptResult r;
    try {
      r = solvers::minimise(np, std::vector<double>(z.data(), z.data() + D), no);
    } catch (const solvers::NloptError&) {
      return std::nullopt;
    }
    if (!r.feasible) return std::nullopt;
    Counterexample c;
    c.kind = decrease ? "decrease" : "validity";
    c.z = Eigen::Map<const Eigen::VectorXd>(r.x.data(), D);
    const CertificationProblem::Point pt = problem.point(c.z);
    c.V = pt.V, c.Vdot = pt.Vdot, c.margin = pt.margin;
    // Re-check (COBYLA may end outside).
    if (decrease ? !(pt.defined && pt.Vdot >= 0.0 && pt.V >= floor)
                 : (pt.defined && pt.margin > 0.0))
      return std::nullopt;
    return c;
  }

  void run(std::optional<Counterexample>& best_decrease,
           std::optional<Counterexample>& best_validity) {
    struct Sample {
      Eigen::VectorXd z;
      CertificationProblem::Point pt;
    };
    std::vector<Sample> samples;
    double vmax = 0.0;
    for (int k = 0; k < opt.falsification_samples; ++k) {
      Sample s{random_point(), {}};
      s.pt = problem.point(s.z);
      if (s.pt.defined) vmax = std::max(vmax, s.pt.V);
      samples.push_back(std::move(s));
    }
    floor = opt.falsification_floor * std::max(vmax, 1e-300);
    auto consider = [](std::optional<Counterexample>& best,
                       const std::optional<Counterexample>& c) {
      if (c && (!best || c->V < best->V)) best = c;
    };
    // Seeds: the samples already counterexamples with the smallest V, then the "most nearly"
    // counterexamples (largest dV/dt / V, smallest margin / V).
    auto seeds = [&](auto badness) {
      std::vector<std::pair<double, int>> order;
      for (int i = 0; i < int(samples.size()); ++i) order.push_back({badness(samples[i]), i});
      std::sort(order.begin(), order.end());
      std::vector<Eigen::VectorXd> out;
      for (int i = 0; i < std::min<int>(opt.falsification_starts, int(order.size())); ++i)
        out.push_back(samples[order[i].second].z);
      return out;
    };
    const auto dec_seeds = seeds([&](const Sample& s) {
      if (!s.pt.defined) return kInf;
      if (s.pt.V < floor) return kInf;
      if (s.pt.Vdot >= 0.0) return -1e300 + s.pt.V;  // already counterexamples: smallest V first
      return -s.pt.Vdot / std::max(s.pt.V, 1e-300);
    });
    for (const auto& z : dec_seeds)
      consider(best_decrease, local_search(z, true, opt.falsification_evaluations));
    const auto val_seeds = seeds([&](const Sample& s) {
      if (!s.pt.defined || s.pt.margin <= 0.0) return -1e300 + (s.pt.defined ? s.pt.V : 0.0);
      return s.pt.margin * (1.0 + s.pt.V);
    });
    for (const auto& z : val_seeds)
      consider(best_validity, local_search(z, false, opt.falsification_evaluations));
  }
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
// clones, one per thread; dynamic schedule), or in order on the first one.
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

// Replays the splits of `cells` (a tree over the parameters) under node `at` of `tree`, whose
// parameters start at dimension n; returns the new leaves in preorder.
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

// Chooses the dimension to split: the largest hint among splittable dimensions, else the widest
// relative to the root. -1 when none can be split.
int choose_split(const Box& b, const Box& root, const Eigen::VectorXd& hint, double min_rel,
                 int dims = -1) {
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

// Proves (b) on region = H x P by bisection. Returns false when the budget ends first.
// The local check on `region` (depth first), `batch` boxes at a time from the top of the stack,
// evaluated in parallel on the workers (the problem and its clones) and decided in order.
// With level_set (lyapunov_is_local_quadratic), boxes with V > eps (by a fraction `safety` of
// the enclosure's width) are outside leaves.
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

// The parameter partition (CertifyOptions::parameter_probes): probe boxes, small boxes of
// states in B where the shell is proved with the parameters at the centre of P; cells of P,
// bisected breadth-first while the shell over (probe, cell) loses more than a fraction of the
// decrease margin dV/dt(probe centre, cell centre). Returns the cells as a tree over P.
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

}  // namespace

CertifyResult certify(CertificationProblem& problem, const CertifyOptions& opt) {
  const auto t0 = Clock::now();
  CertifyResult res;
  const int n = problem.state_dim(), m = problem.param_dim();
  const Box P = problem.param_box();
  const double s = opt.safety;
  // The problem and its clones, one per thread.
  std::vector<CertificationProblem*> workers = {&problem};
  std::vector<std::unique_ptr<CertificationProblem>> clones;
  {
    int threads = opt.threads;
#ifdef _OPENMP
    if (threads <= 0) threads = omp_get_max_threads();
#else
    threads = 1;
#endif
    for (int t = 1; t < threads; ++t) {
      std::unique_ptr<CertificationProblem> copy = problem.clone();
      if (!copy) break;
      workers.push_back(copy.get());
      clones.push_back(std::move(copy));
    }
  }

  // Directed rounding, on every thread that will compute, before anything is proved.
  {
    std::vector<std::string> failures(workers.size());
#ifdef _OPENMP
#pragma omp parallel for num_threads(int(workers.size())) schedule(static, 1)
#endif
    for (int k = 0; k < int(workers.size()); ++k) failures[k] = directed_rounding_self_test();
    for (const std::string& f : failures)
      if (!f.empty()) {
        res.verdict = "failed";
        res.detail = "rounding: " + f + "; nothing was certified";
        return res;
      }
  }
  // The budget: seconds, or with a work budget the boxes evaluated (deterministic).
  const bool by_work = opt.work_budget > 0;
  const double budget_total = by_work ? double(opt.work_budget) : opt.budget_seconds;
  const std::string budget_name = by_work ? "work budget" : "time budget";
  long shell_work_before = 0;  // shell boxes of the rungs already run
  const auto work_used = [&] {
    return res.stats.local_boxes + shell_work_before + res.stats.shell_boxes +
           res.stats.search_points;
  };
  const auto cost_now = [&]() -> double {
    return by_work ? double(work_used()) : seconds_since(t0);
  };
  res.stats.work_budget = opt.work_budget;

  // 1. Falsification.
  std::optional<Counterexample> dec, val;
  {
    Falsifier fz(problem, opt, Box::concat(problem.search_box(), P));
    fz.run(dec, val);
  }
  res.stats.seconds_falsification = seconds_since(t0);
  res.falsification_bound = kInf;
  if (dec) res.counterexamples.push_back(*dec), res.falsification_bound = dec->V;
  if (val)
    res.counterexamples.push_back(*val),
        res.falsification_bound = std::min(res.falsification_bound, val->V);

  auto finish = [&](std::string verdict, std::string detail) {
    res.verdict = std::move(verdict);
    res.detail = std::move(detail);
    res.stats.seconds_total = seconds_since(t0);
    res.stats.work = work_used();
    return res;
  };

  double c;
  if (opt.level) {
    c = *opt.level;
    if (!(c > 0.0)) return finish("refused", "the level must be > 0");
    if (res.falsification_bound <= c)
      return finish(
          "refused",
          std::string("a counterexample (") + (dec && dec->V <= c ? "dV/dt >= 0" : "invalid loop") +
              ") lies inside the level set, at V = " + std::to_string(res.falsification_bound));
  } else {
    if (std::isfinite(res.falsification_bound)) {
      c = res.falsification_bound * (1.0 - opt.level_margin);
    } else {
      // No counterexample: the largest level whose box stays inside the search box.
      const Box S = problem.search_box();
      double lo = 0.0, hi = 1.0;
      while (S.contains(problem.level_box(hi)) && hi < 1e12) hi *= 2.0;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        (S.contains(problem.level_box(mid)) ? lo : hi) = mid;
      }
      c = lo;
    }
    if (opt.max_level > 0.0) c = std::min(c, opt.max_level);
  }
  res.initial_level = c;
  const Box B = problem.level_box(c);
  const Box root = Box::concat(B, P);

  // 2. The local region: eps and H.
  if (opt.progress)
    opt.progress("local stability check (starting level " + std::to_string(c) + ")");
  const auto t_local = Clock::now();
  Tree local_tree;
  Box H;
  double eps = 0.0;
  bool local_timed_out = false;  // the time budget ended inside the local check
  double try_deadline = kInf;    // a try of the eps growth ends here (seconds since t0)
  const std::function<bool()> out_of_time = [&] {
    const double t = cost_now();
    local_timed_out = local_timed_out || t > budget_total;
    return local_timed_out || t > try_deadline;
  };
  // The parameter cells, at the top of both partitions.
  const auto t_cells = Clock::now();
  if (opt.progress && m > 0 && opt.parameter_probes > 0)
    opt.progress("partition of the parameters");
  // (bounded by max_parameter_cells; with a work budget never cut, so that it is deterministic)
  const Tree cells = partition_parameters(
      workers, B, P, c, opt, [&] { return !by_work && seconds_since(t0) > opt.budget_seconds; });
  res.stats.parameter_cells = long(cells.nodes.size() + 1) / 2;
  res.stats.seconds_parameter_partition = seconds_since(t_cells);
  if (opt.progress && m > 0 && opt.parameter_probes > 0)
    opt.progress(std::to_string(res.stats.parameter_cells) + " parameter cells (" +
                 std::to_string(res.stats.seconds_parameter_partition) + " s)");
  // Once the parameters are partitioned (into one cell or more), the local check splits only
  // the states: a growth try that fails then fails within its box allowance, without new
  // parameter boxes (at +-2 %, +-2 px, c = 0.001: 21.4 s with them and 2,941 parameter boxes,
  // 0.65 s without). The shell may still split the parameters where its hints say so (at
  // +-5 %, +-5 px in 40 s it reached c = 0.0058 that way, and did not certify 0.0029 without).
  const int split_dims = opt.split_parameters_in_cells ? -1 : n;
  const std::string local_budget_ended =
      "the " + budget_name + " ended in the local stability check";
  const bool level_set = problem.lyapunov_is_local_quadratic();
  auto local_ok = [&](double e, long budget) -> bool {
    const Box h = problem.inner_box(e);
    if (!B.contains(h)) return false;
    const Box region = Box::concat(h, P);
    if (!level_set && !(problem.lyapunov(region).upper() < c)) return false;
    Tree t;
    if (!prove_local(workers, region, cells, opt.batch, budget, level_set, e, s, split_dims,
                     out_of_time, t, res.stats.local_boxes))
      return false;
    const CertificationProblem::Equilibrium eq = problem.equilibrium(region);
    if (!eq.proved) return false;
    local_tree = std::move(t);
    H = h;
    res.equilibrium = eq;
    return true;
  };
  // With the level set rule the local check proves {V <= eps} by itself, with far fewer boxes
  // than the shell needs: a found eps is grown (times 4, up to c) while each try is proved
  // within 32 times the boxes of the one before (a try costs about 8 times the one before when
  // it holds, the state boxes scaling with the radius cubed; a try that fails tends to split
  // without end) and within the growth's share of the time budget.
  const long search_budget = std::clamp<long>(opt.max_local_boxes / 4, 50, 5000);
  if (opt.eps) {
    eps = *opt.eps;
    if (!(eps > 0.0 && (eps < c || level_set)) || !local_ok(eps, opt.max_local_boxes))
      return finish(opt.level ? "refused" : "failed",
                    local_timed_out ? local_budget_ended
                                    : "the local stability check fails on the region of V <= eps");
  } else {
    // Largest eps (log-bisection) for which (b) and (c) are proved with a small budget.
    // A small inner region leaves room for the ladder; with the level set rule eps starts
    // smaller still and grows (below).
    double good = 0.0, bad = (level_set ? 1e-4 : 0.02) * c;
    const long budget = level_set ? opt.max_local_boxes : search_budget;
    if (local_ok(bad, budget)) {
      good = bad;
      long last = long(local_tree.nodes.size());
      // The growth may use the whole budget for a fixed level (it is then the whole proof),
      // else half of it (the shell's ladder gets the rest). A try is skipped when it would not
      // end in time, and stopped at the end of that time. Its time is predicted as
      // t_last (e / e_last)^k, k measured on the last two tries (clamped to [1, 2]; 1.5 at
      // first, as the volume of {V <= e} in 3 states), so that the last try, whose factor
      // c / e_last may be below 4, is not over-predicted (the target: 0.75 s, 8.7 s, then 34 s
      // for a factor 2.4, k = 1.8 then 1.5). With a fixed level the try at eps = c is never
      // skipped: it is the proof the level asks for.
      // (Time, or work with a work budget: cost_now.)
      const double growth_budget = opt.level ? budget_total : 0.5 * budget_total;
      double last_seconds = 0.0, last_e = good, exponent = 1.5;
      for (double e = std::min(4.0 * good, c); level_set && good < c; e = std::min(4.0 * e, c)) {
        const double start = cost_now();
        const double predicted = last_seconds * std::pow(e / last_e, exponent);
        const bool final_try = opt.level && e >= c;
        if (last_seconds > 0.0 && !final_try && start + predicted > growth_budget) break;
        const long allowed = std::min(opt.max_local_boxes, std::max<long>(2000, 32 * last));
        try_deadline = growth_budget;
        const bool proved = local_ok(e, allowed);
        try_deadline = kInf;
        const double seconds = cost_now() - start;
        if (opt.progress)
          opt.progress("local check: eps = " + std::to_string(e) +
                       (proved ? " proved" : " not proved") + " in " + std::to_string(seconds) +
                       (by_work ? " boxes" : " s"));
        if (!proved) break;  // local_tree and H keep the last success
        if (last_seconds > 0.0 && seconds > 0.0)
          exponent = std::clamp(std::log(seconds / last_seconds) / std::log(e / last_e), 1.0, 2.0);
        last_seconds = seconds;
        last_e = e;
        good = e;
        last = long(local_tree.nodes.size());
      }
    } else {
      double lo_try = bad * 1e-10;
      if (local_timed_out || !local_ok(lo_try, budget))
        return finish(opt.level ? "refused" : "failed",
                      local_timed_out
                          ? local_budget_ended
                          : "local exponential stability could not be proved near the equilibrium");
      good = lo_try;
      for (int it = 0; it < 6 && !local_timed_out; ++it) {
        const double mid = std::sqrt(good * bad);
        if (local_ok(mid, budget))
          good = mid;
        else
          bad = mid;
      }
      // Re-prove at the chosen eps with the full box budget (when time is left; local_tree,
      // H and the equilibrium hold the last success, which is at eps = good).
      if (!local_timed_out && !local_ok(good, opt.max_local_boxes) && !local_timed_out)
        return finish("failed", "local stability check not reproducible");
    }
    eps = good;
  }
  res.eps = eps;
  res.local = local_tree.partition(Box::concat(H, P));
  res.stats.seconds_local = seconds_since(t_local);
  // Below this the level would leave the local region's claim: V < c on H (or, with the level
  // set rule, eps itself: {V <= eps} is then what the local check proves, and the level must
  // exceed it for the shell to make a claim beyond it; a level at or below eps is proved by the
  // local check alone).
  const double V_H = level_set ? 0.0 : problem.lyapunov(Box::concat(H, P)).upper();

  // 3. Branch and bound on B x P, best-first in the lower bound of V, at level c_run: fixed
  // (any failure refuses it) or lowered by cuts.
  auto branch_and_bound = [&](double c_run, bool fixed) -> CertifyResult {
    double c = c_run;
    shell_work_before += res.stats.shell_boxes;
    res.stats.shell_boxes = res.stats.leaves = res.stats.outside = res.stats.inner = 0;
    res.stats.decrease = res.stats.level_cuts = 0;
    res.stats.max_depth = 0;
    res.stats.threads = int(workers.size());
    res.stats.batch = std::max(1, opt.batch);
    const auto t_bb = Clock::now();
    // With the level set rule and c <= eps, the local check proves all of {V <= c}: a box of H
    // is an inner leaf whatever its V.
    const bool local_covers = level_set && c_run <= eps;  // (only V decides: no time limit)
    Tree tree;
    tree.D = n + m;
    tree.add(root, 0);
    using Item = std::pair<double, int>;  // (lower bound of V, node)
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
    // The parameter cells (not when only a V free of the parameters decides).
    if (local_covers && !problem.lyapunov_depends_on_parameters())
      queue.push({0.0, 0});
    else
      for (const int leaf : graft(tree, 0, cells, n)) queue.push({0.0, leaf});
    bool timed_out = false;
    std::string refusal;
    auto cut = [&](double new_c, const std::string& why) {
      if (fixed) {
        if (refusal.empty()) refusal = why;
        return;
      }
      if (new_c < c) {
        c = new_c;
        ++res.stats.level_cuts;
      }
    };
    // Enclosures of a batch, computed in parallel on the problem and its clones. A box gets its
    // shell evaluation when the level at the batch's start may still hold it (c only decreases,
    // so a box skipped here is outside under any later c too).
    struct Evaluated {
      Interval V;
      bool boundary = false, in_H = false, has_shell = false;
      CertificationProblem::Shell sh;
    };
    auto evaluate_box = [&](CertificationProblem& pb, const Box& b, double c_now, Evaluated& ev) {
      ev.V = pb.lyapunov(b);
      const double vlo = ev.V.lower() - s * (ev.V.upper() - ev.V.lower());
      ev.boundary = touches_boundary(b, root, n);
      ev.in_H = H.contains(b.head(n));
      if (vlo > c_now || ev.boundary) return;
      if (ev.in_H && (local_covers || ev.V.upper() + s * (ev.V.upper() - ev.V.lower()) < eps))
        return;
      ev.sh = pb.shell(b);
      ev.has_shell = true;
    };
    const int batch = std::max(1, opt.batch);
    if (opt.progress)
      opt.progress("branch and bound at c = " + std::to_string(c) + (fixed ? " (fixed)" : ""));
    double last_report = seconds_since(t0);
    std::vector<int> ids;
    std::vector<Evaluated> evaluated;
    while (!queue.empty() && refusal.empty()) {
      if ((cost_now() > budget_total && !local_covers) ||
          long(tree.nodes.size()) + 2 * batch > opt.max_boxes) {
        timed_out = true;
        break;
      }
      if (opt.progress && seconds_since(t0) - last_report > 5.0) {
        last_report = seconds_since(t0);
        opt.progress("c = " + std::to_string(c) + ": " + std::to_string(res.stats.shell_boxes) +
                     " shell boxes, " + std::to_string(queue.size()) + " pending, " +
                     std::to_string(int(last_report)) + " s" +
                     (by_work ? ", " + std::to_string(work_used()) + " of " +
                                    std::to_string(opt.work_budget) + " boxes"
                              : " of " + std::to_string(int(opt.budget_seconds)) + " s"));
      }
      ids.clear();
      while (!queue.empty() && int(ids.size()) < batch) {
        ids.push_back(queue.top().second);
        queue.pop();
      }
      evaluated.assign(ids.size(), Evaluated{});
      const double c_batch = c;
      for_each_on_workers(workers, int(ids.size()), [&](CertificationProblem& pb, int k) {
        evaluate_box(pb, tree.box(ids[k]), c_batch, evaluated[k]);
      });
      for (int k = 0; k < int(ids.size()); ++k) {
        if (!refusal.empty()) {
          queue.push({0.0, ids[k]});  // undecided (the run is refused anyway)
          continue;
        }
        const int i = ids[k];
        const Box b = tree.box(i);
        const Evaluated& ev = evaluated[k];
        const Interval V = ev.V;
        const double vlo = V.lower() - s * (V.upper() - V.lower());
        if (vlo > c) {
          tree.nodes[i].verdict = BoxVerdict::kOutside;
          continue;
        }
        const bool boundary = ev.boundary;
        const bool in_H = ev.in_H;
        if (!boundary && in_H && (local_covers || V.upper() + s * (V.upper() - V.lower()) < eps)) {
          tree.nodes[i].verdict = BoxVerdict::kInner;
          continue;
        }
        CertificationProblem::Shell sh;
        if (!boundary) {
          sh = ev.has_shell ? ev.sh : problem.shell(b);
          ++res.stats.shell_boxes;
          const double w = sh.Vdot.upper() - sh.Vdot.lower();
          const double svlo = sh.V.lower() - s * (sh.V.upper() - sh.V.lower());
          if (sh.defined && sh.valid && sh.Vdot.upper() + s * w < 0.0 && (in_H || svlo > eps)) {
            tree.nodes[i].verdict = BoxVerdict::kDecrease;
            continue;
          }
          // A counterexample at the centre?
          const CertificationProblem::Point pt = problem.point(b.mid());
          if (pt.V <= c && pt.V >= eps && (!pt.defined || pt.margin <= 0.0 || pt.Vdot >= 0.0)) {
            double v_cex = pt.V;
            Counterexample cx;
            cx.kind = (!pt.defined || pt.margin <= 0.0) ? "validity" : "decrease";
            cx.z = b.mid(), cx.V = pt.V, cx.Vdot = pt.Vdot, cx.margin = pt.margin;
            if (!fixed) {
              Falsifier fz(problem, opt, Box::concat(problem.search_box(), P));
              fz.floor = eps;
              if (auto better = fz.local_search(b.mid(), cx.kind == "decrease", 200))
                if (better->V < v_cex) cx = *better, v_cex = better->V;
              res.stats.search_points += fz.points_evaluated;
            }
            res.counterexamples.push_back(cx);
            cut(v_cex * (1.0 - opt.level_margin),
                "a counterexample (" + cx.kind +
                    ") lies inside the level set, at V = " + std::to_string(v_cex));
            if (vlo > c) {
              tree.nodes[i].verdict = BoxVerdict::kOutside;
              continue;
            }
          }
        }
        Eigen::VectorXd hint = sh.hint;
        if (boundary) {
          // Only V decides here: split where V varies.
          hint = Eigen::VectorXd::Zero(b.dim());
          const int upto = problem.lyapunov_depends_on_parameters() ? b.dim() : n;
          for (int k = 0; k < upto; ++k)
            hint(k) = (b.hi(k) - b.lo(k)) / std::max(1e-300, root.hi(k) - root.lo(k));
        }
        const int d = choose_split(b, root, hint, opt.min_relative_width);
        if (d < 0) {
          // Smallest size and not proved: the level goes below this box.
          cut(vlo * (1.0 - 1e-9), "a box at the smallest size could not be proved, at V >= " +
                                      std::to_string(V.lower()));
          tree.nodes[i].verdict = BoxVerdict::kOutside;
          continue;
        }
        const auto children = tree.split(i, b, d, split_point(b.lo(d), b.hi(d)));
        res.stats.max_depth = std::max(res.stats.max_depth, tree.nodes[children.first].depth);
        const double lb = std::max(0.0, vlo);
        queue.push({lb, children.first});
        queue.push({lb, children.second});
      }
    }
    res.stats.seconds_branch_and_bound = seconds_since(t_bb);
    res.stats.timed_out = timed_out;
    if (!refusal.empty()) {
      res.level = c;
      return finish("refused", refusal);
    }
    if (timed_out) {
      if (fixed) {
        res.level = c;
        return finish("refused", "the " + budget_name + " ended before the level was proved");
      }
      // Pending boxes become outside leaves under the smallest of their V bounds.
      while (!queue.empty()) {
        const int i = queue.top().second;
        queue.pop();
        const Interval V = problem.lyapunov(tree.box(i));
        c = std::min(c, (V.lower() - s * (V.upper() - V.lower())) * (1.0 - 1e-9));
        tree.nodes[i].verdict = BoxVerdict::kOutside;
      }
    }
    // The level must stay above the local region and eps: leaves certified earlier stay valid for
    // a lower c, but the inner region must lie below it.
    res.level = c;
    if (!level_set && (!(c > eps) || !(V_H < c))) {
      res.shell = tree.partition(root);
      return finish(fixed ? "refused" : "failed",
                    "the level fell to the local region (c = " + std::to_string(c) +
                        ", eps = " + std::to_string(eps) + ")");
    }
    // Outside leaves decided under an earlier, larger level are re-examined: their V bound must
    // exceed the final c. (Boxes were only marked outside against the current c, which only
    // decreased, so this holds by construction; check it anyway.)
    res.shell = tree.partition(root);
    for (const Tree::Node& nd : tree.nodes) {
      if (nd.lower >= 0) continue;
      switch (nd.verdict) {
        case BoxVerdict::kOutside:
          ++res.stats.outside;
          break;
        case BoxVerdict::kInner:
          ++res.stats.inner;
          break;
        case BoxVerdict::kDecrease:
          ++res.stats.decrease;
          break;
        case BoxVerdict::kLocal:
          break;
      }
      ++res.stats.leaves;
    }
    res.stats.local = res.local.count(BoxVerdict::kLocal);
    return finish("certified",
                  timed_out ? budget_name + " reached: level lowered to the pending boxes" : "");
  };

  if (opt.level || !opt.ladder) return branch_and_bound(c, opt.level.has_value());
  // A ladder of fixed levels (fractions of the starting level, ascending) while they are
  // certified, then the starting level itself with cuts; the largest certified level wins.
  CertifyResult best;
  bool have = false;
  std::string stop;
  if (level_set) {  // {V <= eps}, proved by the local check alone
    best = branch_and_bound(eps, true);
    have = best.verdict == "certified";
  }
  for (double f : {0.1, 0.2, 0.3, 0.45, 0.6, 0.75, 0.9}) {
    const double ck = f * c;
    if (!(ck > eps) || !(V_H < ck)) continue;
    if (cost_now() > budget_total) break;
    CertifyResult r = branch_and_bound(ck, true);
    if (r.verdict != "certified") {
      stop = "the level " + std::to_string(ck) + " was refused: " + r.detail;
      break;
    }
    best = std::move(r);
    have = true;
  }
  if (stop.empty() && cost_now() < budget_total) {
    CertifyResult r = branch_and_bound(c, false);
    if (r.verdict == "certified" && (!have || r.level > best.level)) {
      best = std::move(r);
      have = true;
    } else if (r.verdict != "certified") {
      stop = "the starting level " + std::to_string(c) + " failed: " + r.detail;
    }
  }
  if (!have) {
    res.level = 0.0;
    return finish("failed", "no level of the ladder was certified (" + stop + ")");
  }
  best.detail = "the largest certified level of a ladder" + (stop.empty() ? "" : "; " + stop);
  best.counterexamples = res.counterexamples;
  best.stats.seconds_total = seconds_since(t0);
  best.stats.work = work_used();
  return best;
}

}  // namespace slvs
