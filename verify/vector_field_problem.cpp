// VectorFieldProblem (certify.hpp): a parametric vector field dz/dt = f(x; p) and a quadratic
// V as a CertificationProblem. Compiled with -frounding-math.
#include <slvs/verify/certify.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

namespace slvs::inline verify {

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
    e.method = EquilibriumProof::kExact;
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
      e.method = EquilibriumProof::kKrawczyk;
      e.box = X;
      return e;
    }
  }
  e.detail = "Krawczyk's test failed around the candidate's centre";
  return e;
}

}  // namespace slvs::inline verify
