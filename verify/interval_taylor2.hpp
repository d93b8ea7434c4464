// Second-order Taylor models over an interval type (docs/certify.md section 2.3), as
// interval_taylor.hpp: FastInterval for the certifier, MpfiInterval for the checker.
//
// A box Z of z in R^N is mapped to normalised symbols t in [-1, 1]^N: z_k = m_k + h_k t_k. A
// second-order Taylor model u = (c, g, H, r) encloses u(z) on Z when, for every z in Z,
//   u(z) in c + sum_k g_k t_k + sum_{k <= l} H_kl t_k t_l + r
// (all coefficients intervals; H stored as its upper triangle). The quadratic part is kept
// exactly through sums and products; what a product creates beyond degree 2 (L_a Q_b + Q_a L_b +
// Q_a Q_b, and the remainders times the other factor) is bounded in r, which is cubic in the box
// width. The reciprocal, sqrt and atan use exact third-order identities or the Lagrange
// remainder, with d = a - c over its range D and a over its range A:
//   1/a      = 1/c - d/c^2 + d^2/c^3 - d^3 / (c^3 a),
//   sqrt(a)  = sqrt(c) + d / (2 sqrt c) - d^2 / (8 c^(3/2)) + d^3 xi^(-5/2) / 16,
//   atan(a)  = atan(c) + d / (1 + c^2) - c d^2 / (1 + c^2)^2 + atan'''(xi) d^3 / 6,
//              atan'''(x) = (6 x^2 - 2) / (1 + x^2)^3,
// xi in A. Used where first-order models lose the correlations that matter: the parameter-only
// stage of the servo loop (s*(p), L*(p) and its pseudo-inverse), whose first-order terms cancel
// between opposite lasers so that its variation is mostly quadratic in p.
//
// Over FastInterval, inside a RoundingGuard, in -frounding-math translation units; over another
// interval type, every bound in its arithmetic (interval_taylor.hpp).
#pragma once

#include <array>
#include <cmath>

#include <slvs/verify/interval_taylor.hpp>

namespace slvs::inline verify {

template <int N, class I = FastInterval>
class TaylorModel2 : public taylor_detail::ModelOperators<TaylorModel2<N, I>> {
 public:
  using FI = I;
  static constexpr int kQuadratic = N * (N + 1) / 2;
  // Index of H_kl, k <= l, in h.
  static constexpr int index(int k, int l) { return k * (2 * N - k + 1) / 2 + (l - k); }

  FI c;
  std::array<FI, N> g;
  std::array<FI, kQuadratic> h;
  FI r;

  TaylorModel2() : c(0.0), r(0.0) { clear(); }
  TaylorModel2(double v) : c(v), r(0.0) { clear(); }       // NOLINT
  TaylorModel2(int v) : c(double(v)), r(0.0) { clear(); }  // NOLINT
  TaylorModel2(const FI& v) : c(v), r(0.0) { clear(); }    // NOLINT: a constant interval

  // z_k over `range`; the whole line (taylor_detail).
  static TaylorModel2 variable(const FI& range, int k) {
    return taylor_detail::variable_model<TaylorModel2>(range, k);
  }
  static TaylorModel2 whole() { return taylor_detail::whole_model<TaylorModel2>(); }

  bool is_constant() const {
    if (!zero(r)) return false;
    for (const FI& v : g)
      if (!zero(v)) return false;
    for (const FI& v : h)
      if (!zero(v)) return false;
    return true;
  }

  // Ranges over the box of the linear part, the quadratic part, and u - c.
  FI linear_range() const { return taylor_detail::symmetric_sum(g); }
  FI quadratic_range() const {
    FI s(0.0);
    for (int k = 0; k < N; ++k) {
      s += h[index(k, k)] * FI(0.0, 1.0);
      for (int l = k + 1; l < N; ++l) s += h[index(k, l)] * FI(-1.0, 1.0);
    }
    return s;
  }
  FI deviation() const { return linear_range() + quadratic_range() + r; }
  FI range() const { return c + deviation(); }

  friend TaylorModel2 operator+(const TaylorModel2& a, const TaylorModel2& b) {
    TaylorModel2 u;
    u.c = a.c + b.c;
    for (int k = 0; k < N; ++k) u.g[k] = a.g[k] + b.g[k];
    for (int q = 0; q < kQuadratic; ++q) u.h[q] = a.h[q] + b.h[q];
    u.r = a.r + b.r;
    return u;
  }
  friend TaylorModel2 operator-(const TaylorModel2& a) {
    TaylorModel2 u;
    u.c = -a.c;
    for (int k = 0; k < N; ++k) u.g[k] = -a.g[k];
    for (int q = 0; q < kQuadratic; ++q) u.h[q] = -a.h[q];
    u.r = -a.r;
    return u;
  }
  friend TaylorModel2 operator-(const TaylorModel2& a, const TaylorModel2& b) { return a + (-b); }

  // a * b for a constant interval s.
  friend TaylorModel2 scaled(const TaylorModel2& a, const FI& s) {
    TaylorModel2 u;
    u.c = a.c * s;
    for (int k = 0; k < N; ++k) u.g[k] = a.g[k] * s;
    for (int q = 0; q < kQuadratic; ++q) u.h[q] = a.h[q] * s;
    u.r = a.r * s;
    return u;
  }

  friend TaylorModel2 operator*(const TaylorModel2& a, const TaylorModel2& b) {
    if (b.is_constant()) return scaled(a, b.c);
    if (a.is_constant()) return scaled(b, a.c);
    TaylorModel2 u;
    u.c = a.c * b.c;
    for (int k = 0; k < N; ++k) u.g[k] = a.c * b.g[k] + b.c * a.g[k];
    for (int k = 0; k < N; ++k) {
      for (int l = k; l < N; ++l) {
        const int q = index(k, l);
        const FI lin = k == l ? a.g[k] * b.g[k] : a.g[k] * b.g[l] + a.g[l] * b.g[k];
        u.h[q] = a.c * b.h[q] + b.c * a.h[q] + lin;
      }
    }
    // Beyond degree 2: L_a Q_b + Q_a L_b + Q_a Q_b, and the remainders: (A + r_a)(B + r_b) =
    // A B + r_a (B + r_b) + r_b A with A, B the polynomial parts.
    const FI La = a.linear_range(), Lb = b.linear_range();
    const FI Qa = a.quadratic_range(), Qb = b.quadratic_range();
    u.r = La * Qb + Qa * Lb + Qa * Qb + a.r * b.range() + b.r * (a.c + La + Qa);
    return u;
  }
  friend TaylorModel2 operator/(const TaylorModel2& a, const TaylorModel2& b) {
    if (b.is_constant()) return scaled(a, FI(1.0) / b.c);
    return a * reciprocal(b);
  }
  friend TaylorModel2 reciprocal(const TaylorModel2& a) {
    const FI A = a.range();
    if (A.contains_zero() || a.c.contains_zero()) {
      return taylor_detail::undefined_model<TaylorModel2>("reciprocal of a Taylor model holding 0");
    }
    const FI ic = FI(1.0) / a.c;
    if (a.is_constant()) return TaylorModel2(ic);
    const TaylorModel2 d = a.centred();
    const FI D = d.range();
    TaylorModel2 u = TaylorModel2(ic) - scaled(d, square(ic)) + scaled(d * d, square(ic) * ic);
    u.r += -(D * D * D) / (a.c * a.c * a.c * A);
    return u;
  }
  friend TaylorModel2 sqrt(const TaylorModel2& a) {
    const FI A = a.range();
    if (!(A.lower() > 0.0) || !(a.c.lower() > 0.0)) return taylor_detail::sqrt_near_zero(a, A);
    const FI s = sqrt(a.c);
    if (a.is_constant()) return TaylorModel2(s);
    const TaylorModel2 d = a.centred();
    const FI D = d.range();
    TaylorModel2 u = TaylorModel2(s) + scaled(d, FI(1.0) / (FI(2.0) * s)) -
                     scaled(d * d, FI(1.0) / (FI(8.0) * s * a.c));
    u.r += (D * D * D) / (FI(16.0) * A * A * sqrt(A));
    return u;
  }
  friend TaylorModel2 square(const TaylorModel2& a) { return a * a; }
  // atan with atan_c an enclosure of atan over c.
  static TaylorModel2 atan_with(const TaylorModel2& a, const FI& atan_c) {
    if (a.is_constant() && a.c.lower() == a.c.upper()) return TaylorModel2(atan_c);
    const FI A = hull(a.range(), a.c);
    const TaylorModel2 d = a.centred();
    const FI D = d.range();
    const FI q = FI(1.0) + square(a.c);
    const FI QA = FI(1.0) + square(A);
    const FI third = (FI(6.0) * square(A) - FI(2.0)) / (QA * QA * QA);  // atan''' over A
    TaylorModel2 u = TaylorModel2(atan_c) + scaled(d, FI(1.0) / q) - scaled(d * d, a.c / square(q));
    u.r += third * (D * D * D) / FI(6.0);
    return u;
  }
  friend bool operator==(const TaylorModel2& a, const TaylorModel2& b) {
    if (!(a.c == b.c) || !(a.r == b.r)) return false;
    for (int k = 0; k < N; ++k)
      if (!(a.g[k] == b.g[k])) return false;
    for (int q = 0; q < kQuadratic; ++q)
      if (!(a.h[q] == b.h[q])) return false;
    return true;
  }

 private:
  static bool zero(const FI& v) { return v.lower() == 0.0 && v.upper() == 0.0; }
  void clear() {
    g.fill(FI(0.0));
    h.fill(FI(0.0));
  }
  // u - c (the same model with a zero constant term).
  TaylorModel2 centred() const {
    TaylorModel2 d = *this;
    d.c = FI(0.0);
    return d;
  }
};

}  // namespace slvs::inline verify

namespace Eigen {
template <int N, class I>
struct NumTraits<slvs::TaylorModel2<N, I>>
    : slvs::IntervalNumTraits<slvs::TaylorModel2<N, I>, 16, 80, 400> {};
}  // namespace Eigen
