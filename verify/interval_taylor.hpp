// First-order Taylor models over an interval type (docs/certify.md section 2.3): FastInterval
// for the certifier, MpfiInterval for the independent checker (check_certificate.hpp).
//
// A box Z of z in R^D is mapped to normalised symbols t in [-1, 1]^D: z_k = m_k + h_k t_k. A
// Taylor model u = (c, g, r) encloses a function u(z) on Z when, for every z in Z,
//   u(z) in c + sum_k g_k t_k + r
// (c, g_k, r intervals: c the value at the centre, g_k the first-order coefficients, r the
// remainder). Sums are exact on the linear part; a product keeps c_a g_b + c_b g_a and bounds the
// rest, (L_a + r_a)(L_b + r_b) + c_a r_b + c_b r_a, in r; the reciprocal, sqrt and atan use exact
// second-order identities or the Lagrange remainder:
//   1/a      = 1/c - (a - c)/c^2 + (a - c)^2 / (c^2 a),
//   sqrt(a)  = sqrt(c) + (a - c)/(2 sqrt c) - (a - c)^2 / (2 sqrt(c) (sqrt(a) + sqrt(c))^2),
//   atan(a)  = atan(c) + (a - c)/(1 + c^2) + atan''(xi) (a - c)^2 / 2,  atan''(x) = -2x/(1+x^2)^2,
// with a over its range A (which must exclude 0 for 1/a, be > 0 for sqrt). First-order
// dependencies (the symmetric spots of the cross, s and s*(p) sharing the parameters) then
// cancel exactly, and the overestimation is quadratic in the box width instead of linear.
//
// Over FastInterval, the same contract as FastInterval: inside a RoundingGuard, in
// -frounding-math translation units. Over another interval type I (with + - * /, sqrt, square,
// hull, mag, mid, contains_zero, I::whole() and mark_undefined_for(I) found by lookup), every
// bound is computed in I's arithmetic.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <type_traits>

#include <slvs/verify/interval_fast.hpp>
#include <slvs/verify/interval_num_traits.hpp>

namespace slvs::inline verify {

namespace taylor_detail {
// The enclosure [-s, s] of a sum of magnitudes: in double arithmetic rounding upward for
// FastInterval (inside its RoundingGuard), in I's arithmetic otherwise.
template <class I, std::size_t N>
I symmetric_sum(const std::array<I, N>& g) {
  if constexpr (std::is_same_v<I, FastInterval>) {
    double s = 0.0;  // rounds upward (RoundingGuard)
    for (const I& v : g) s += v.mag();
    return I(-s, s);
  } else {
    I s(0.0);
    for (const I& v : g) s += I(v.mag());
    return I(-s.upper(), s.upper());
  }
}
// A first- or second-order model (c, g, ...) of z_k over `range`: c = the midpoint, g_k = a
// half-width covering the range; k outside [0, N): the constant range.
template <class Model, class I>
Model variable_model(const I& range, int k) {
  Model u;
  const double m = range.mid();
  const double h = std::max((I(range.upper()) - I(m)).upper(), (I(m) - I(range.lower())).upper());
  u.c = I(m);
  if (k >= 0 && k < int(u.g.size()))
    u.g[k] = I(h);
  else
    u.c = range;
  return u;
}
// The whole line (an undefined value).
template <class Model>
Model whole_model() {
  Model u;
  u.c = Model::FI::whole();
  return u;
}
// The operators a Taylor model derives from its own binary + - * / and ==, for Model derived
// from ModelOperators<Model>: the compound assignments (u op= o is u = u op o), unary plus, !=.
template <class Model>
class ModelOperators {
 public:
  Model& operator+=(const Model& o) { return self() = self() + o; }
  Model& operator-=(const Model& o) { return self() = self() - o; }
  Model& operator*=(const Model& o) { return self() = self() * o; }
  Model& operator/=(const Model& o) { return self() = self() / o; }
  friend Model operator+(const Model& a) { return a; }
  friend bool operator!=(const Model& a, const Model& b) { return !(a == b); }

 private:
  Model& self() { return static_cast<Model&>(*this); }
};
template <class I>
void mark_undefined(const char* why) {
  if constexpr (std::is_same_v<I, FastInterval>)
    interval_mark_undefined(why);
  else
    mark_undefined_for(I(0.0));
}
// The whole line, marked undefined (why: FastInterval's message).
template <class Model>
Model undefined_model(const char* why) {
  mark_undefined<typename Model::FI>(why);
  return whole_model<Model>();
}
// sqrt(a) when a's range A or its centre is not above 0: undefined when A is below 0 or the
// centre is not above 0; else A touches 0, and the interval square root over A's non-negative
// part (no polynomial part).
template <class Model>
Model sqrt_near_zero(const Model& a, const typename Model::FI& A) {
  using FI = typename Model::FI;
  if (A.upper() < 0.0 || !(a.c.lower() > 0.0))
    return undefined_model<Model>("square root of a Taylor model below 0");
  return Model(sqrt(FI(std::max(0.0, A.lower()), A.upper())));
}
}  // namespace taylor_detail

template <int N, class I = FastInterval>
class TaylorModel : public taylor_detail::ModelOperators<TaylorModel<N, I>> {
 public:
  using FI = I;
  FI c;
  std::array<FI, N> g;
  FI r;

  TaylorModel() : c(0.0), r(0.0) { g.fill(FI(0.0)); }
  TaylorModel(double v) : c(v), r(0.0) { g.fill(FI(0.0)); }       // NOLINT
  TaylorModel(int v) : c(double(v)), r(0.0) { g.fill(FI(0.0)); }  // NOLINT
  TaylorModel(const FI& v) : c(v), r(0.0) { g.fill(FI(0.0)); }    // NOLINT: a constant interval

  // z_k over `range`; the whole line (taylor_detail).
  static TaylorModel variable(const FI& range, int k) {
    return taylor_detail::variable_model<TaylorModel>(range, k);
  }
  static TaylorModel whole() { return taylor_detail::whole_model<TaylorModel>(); }

  // Sum of |g_k| (an upper bound), as [-s, s].
  FI linear_bound() const { return taylor_detail::symmetric_sum(g); }
  // The enclosure of u over the box.
  FI range() const { return c + linear_bound() + r; }
  // u - c over the box (the linear part and the remainder).
  FI deviation() const { return linear_bound() + r; }

  friend TaylorModel operator+(const TaylorModel& a, const TaylorModel& b) {
    TaylorModel u;
    u.c = a.c + b.c;
    for (int k = 0; k < N; ++k) u.g[k] = a.g[k] + b.g[k];
    u.r = a.r + b.r;
    return u;
  }
  friend TaylorModel operator-(const TaylorModel& a, const TaylorModel& b) {
    TaylorModel u;
    u.c = a.c - b.c;
    for (int k = 0; k < N; ++k) u.g[k] = a.g[k] - b.g[k];
    u.r = a.r - b.r;
    return u;
  }
  friend TaylorModel operator-(const TaylorModel& a) {
    TaylorModel u;
    u.c = -a.c;
    for (int k = 0; k < N; ++k) u.g[k] = -a.g[k];
    u.r = -a.r;
    return u;
  }
  friend TaylorModel operator*(const TaylorModel& a, const TaylorModel& b) {
    bool a_const = true, b_const = true;
    for (int k = 0; k < N; ++k) {
      a_const = a_const && a.g[k].lower() == 0.0 && a.g[k].upper() == 0.0;
      b_const = b_const && b.g[k].lower() == 0.0 && b.g[k].upper() == 0.0;
    }
    // A constant factor (no linear part, no remainder) scales the other one.
    if (b_const && zero(b.r)) return scaled(a, b.c);
    if (a_const && zero(a.r)) return scaled(b, a.c);
    TaylorModel u;
    u.c = a.c * b.c;
    for (int k = 0; k < N; ++k) {  // skipping exact zeros (most symbols are absent)
      const bool az = zero(a.g[k]), bz = zero(b.g[k]);
      u.g[k] =
          az ? (bz ? FI(0.0) : a.c * b.g[k]) : (bz ? b.c * a.g[k] : a.c * b.g[k] + b.c * a.g[k]);
    }
    if (a_const && b_const) {
      u.r = a.c * b.r + b.c * a.r + a.r * b.r;
    } else {
      u.r = a.c * b.r + b.c * a.r + a.deviation() * b.deviation();
    }
    return u;
  }
  friend TaylorModel operator/(const TaylorModel& a, const TaylorModel& b) {
    return a * reciprocal(b);
  }
  friend TaylorModel reciprocal(const TaylorModel& a) {
    const FI A = a.range();
    if (A.contains_zero() || a.c.contains_zero()) {
      return taylor_detail::undefined_model<TaylorModel>("reciprocal of a Taylor model holding 0");
    }
    TaylorModel u;
    const FI c2 = square(a.c);
    u.c = FI(1.0) / a.c;
    for (int k = 0; k < N; ++k) u.g[k] = -a.g[k] / c2;
    u.r = -a.r / c2 + square(a.deviation()) / (c2 * A);
    return u;
  }
  friend TaylorModel sqrt(const TaylorModel& a) {
    const FI A = a.range();
    if (!(A.lower() > 0.0) || !(a.c.lower() > 0.0)) return taylor_detail::sqrt_near_zero(a, A);
    TaylorModel u;
    const FI s = sqrt(a.c);
    const FI two_s = FI(2.0) * s;
    u.c = s;
    for (int k = 0; k < N; ++k) u.g[k] = a.g[k] / two_s;
    u.r = a.r / two_s - square(a.deviation()) / (two_s * square(sqrt(A) + s));
    return u;
  }
  friend TaylorModel square(const TaylorModel& a) {
    TaylorModel u;
    u.c = square(a.c);
    for (int k = 0; k < N; ++k) u.g[k] = FI(2.0) * a.c * a.g[k];
    u.r = FI(2.0) * a.c * a.r + square(a.deviation());
    return u;
  }
  // atan with atan_c an enclosure of atan over c.
  static TaylorModel atan_with(const TaylorModel& a, const FI& atan_c) {
    const FI A = hull(a.range(), a.c);
    TaylorModel u;
    const FI d1 = FI(1.0) / (FI(1.0) + square(a.c));
    const FI d2 = FI(-2.0) * A / square(FI(1.0) + square(A));  // atan'' over A
    u.c = atan_c;
    for (int k = 0; k < N; ++k) u.g[k] = a.g[k] * d1;
    u.r = a.r * d1 + FI(0.5) * d2 * square(a.deviation());
    return u;
  }
  // Identity of the representation (Eigen's generic code compares constants).
  friend bool operator==(const TaylorModel& a, const TaylorModel& b) {
    if (!(a.c == b.c) || !(a.r == b.r)) return false;
    for (int k = 0; k < N; ++k)
      if (!(a.g[k] == b.g[k])) return false;
    return true;
  }

 private:
  static bool zero(const FI& v) { return v.lower() == 0.0 && v.upper() == 0.0; }
  static TaylorModel scaled(const TaylorModel& a, const FI& s) {
    TaylorModel u;
    u.c = a.c * s;
    for (int k = 0; k < N; ++k) u.g[k] = a.g[k] * s;
    u.r = a.r * s;
    return u;
  }
};

}  // namespace slvs::inline verify

namespace Eigen {
template <int N, class I>
struct NumTraits<slvs::TaylorModel<N, I>>
    : slvs::IntervalNumTraits<slvs::TaylorModel<N, I>, 8, 40, 120> {};
}  // namespace Eigen
