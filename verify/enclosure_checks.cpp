// The interval tests of the certifier (certify.hpp): V over a box, positive definiteness of
// -(P J + J' P)/2, the ellipsoid's box, Krawczyk's operator. Compiled with -frounding-math.
#include <slvs/verify/certify.hpp>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace slvs::inline verify {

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

}  // namespace slvs::inline verify
