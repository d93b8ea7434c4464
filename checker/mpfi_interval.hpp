// MPFI intervals (libmpfi: MPFR bounds with directed rounding) as a scalar for the independent
// certificate checker (check_certificate.hpp). Internal header of the analysis library.
//
// MpfiInterval owns an mpfi_t of 53-bit precision: every operation encloses the exact result
// (MPFI's contract), whatever the FPU rounding mode. An operation whose result is not a finite
// interval (a division by an interval holding 0, a square root of negative numbers) sets a
// thread-local flag (mpfi_undefined()): a computation with the flag set proves nothing.
#pragma once

#include <mpfi.h>
#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <slvs/verify/interval_num_traits.hpp>
#include <vector>

namespace slvs::inline checker {

inline thread_local bool mpfi_undefined_flag = false;
inline bool mpfi_undefined() {
  return mpfi_undefined_flag;
}
inline void clear_mpfi_undefined() {
  mpfi_undefined_flag = false;
}

namespace mpfi_detail {
// Initialised mpfi values of this thread, reused instead of allocating (mpfi_init2 allocates
// the limbs of both bounds).
struct Pool {
  std::vector<__mpfi_struct> free;
  ~Pool() {
    for (__mpfi_struct& v : free) mpfi_clear(&v);
  }
};
inline thread_local Pool pool;
}  // namespace mpfi_detail

class MpfiInterval {
 public:
  static constexpr mpfr_prec_t kPrecision = 53;
  MpfiInterval() { acquire(), mpfi_set_d(v(), 0.0); }
  MpfiInterval(double d) { acquire(), mpfi_set_d(v(), d), check(); }  // NOLINT
  MpfiInterval(int d) { acquire(), mpfi_set_si(v(), d); }             // NOLINT
  MpfiInterval(double lo, double hi) {
    acquire();
    mpfi_interv_d(v(), lo, hi);
    check();
  }
  MpfiInterval(const MpfiInterval& o) { acquire(), mpfi_set(v(), o.v()); }
  MpfiInterval& operator=(const MpfiInterval& o) {
    if (this != &o) mpfi_set(v(), o.v());
    return *this;
  }
  ~MpfiInterval() {
    auto& f = mpfi_detail::pool.free;
    if (f.size() < (1u << 20))
      f.push_back(s_);
    else
      mpfi_clear(&s_);
  }

  static MpfiInterval whole() {
    MpfiInterval r;
    mpfi_interv_d(r.v(), -std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity());
    return r;
  }
  // Bounds rounded outward to doubles.
  double lower() const { return mpfr_get_d(&s_.left, MPFR_RNDD); }
  double upper() const { return mpfr_get_d(&s_.right, MPFR_RNDU); }
  double mid() const {
    const double l = lower(), u = upper();
    if (!std::isfinite(l) || !std::isfinite(u))
      return std::isfinite(l) ? l : (std::isfinite(u) ? u : 0.0);
    const double m = l + 0.5 * (u - l);
    return (m >= l && m <= u) ? m : l;
  }
  double mag() const { return std::max(std::abs(lower()), std::abs(upper())); }
  bool contains_zero() const { return lower() <= 0.0 && upper() >= 0.0; }

#define SLVS_MPFI_BINARY(op, fn)                                                  \
  friend MpfiInterval operator op(const MpfiInterval& a, const MpfiInterval& b) { \
    MpfiInterval r;                                                               \
    fn(r.v(), a.v(), b.v());                                                      \
    r.check();                                                                    \
    return r;                                                                     \
  }                                                                               \
  MpfiInterval& operator op##=(const MpfiInterval& b) {                           \
    return *this = *this op b;                                                    \
  }
  SLVS_MPFI_BINARY(+, mpfi_add)
  SLVS_MPFI_BINARY(-, mpfi_sub)
  SLVS_MPFI_BINARY(*, mpfi_mul)
#undef SLVS_MPFI_BINARY
  friend MpfiInterval operator/(const MpfiInterval& a, const MpfiInterval& b) {
    MpfiInterval r;
    if (b.contains_zero()) {
      mpfi_undefined_flag = true;
      return whole();
    }
    mpfi_div(r.v(), a.v(), b.v());
    r.check();
    return r;
  }
  MpfiInterval& operator/=(const MpfiInterval& b) {
    return *this = *this / b;
  }
  friend MpfiInterval operator-(const MpfiInterval& a) {
    MpfiInterval r;
    mpfi_neg(r.v(), a.v());
    return r;
  }
  friend MpfiInterval operator+(const MpfiInterval& a) {
    return a;
  }
  friend MpfiInterval sqrt(const MpfiInterval& a) {
    if (a.lower() < 0.0) {
      mpfi_undefined_flag = true;
      return whole();
    }
    return checked_unary(mpfi_sqrt, a);
  }
  friend MpfiInterval square(const MpfiInterval& a) {
    return checked_unary(mpfi_sqr, a);
  }
  friend MpfiInterval abs(const MpfiInterval& a) {
    MpfiInterval r;
    mpfi_abs(r.v(), a.v());
    return r;
  }
  friend MpfiInterval atan(const MpfiInterval& a) {
    return checked_unary(mpfi_atan, a);
  }
  friend MpfiInterval hull(const MpfiInterval& a, const MpfiInterval& b) {
    MpfiInterval r;
    mpfi_union(r.v(), a.v(), b.v());
    return r;
  }
  // Identity of the representation (Eigen's generic code compares constants).
  friend bool operator==(const MpfiInterval& a, const MpfiInterval& b) {
    return a.lower() == b.lower() && a.upper() == b.upper();
  }
  friend bool operator!=(const MpfiInterval& a, const MpfiInterval& b) {
    return !(a == b);
  }

 private:
  void acquire() {
    auto& f = mpfi_detail::pool.free;
    if (f.empty()) {
      mpfi_init2(&s_, kPrecision);
    } else {
      s_ = f.back();
      f.pop_back();
    }
  }
  mpfi_ptr v() {
    return &s_;
  }
  mpfi_srcptr v() const {
    return &s_;
  }
  void check() {
    if (mpfi_nan_p(v()) || mpfi_inf_p(v())) mpfi_undefined_flag = true;
  }
  // fn(a) (an MPFI function of one operand), checked.
  static MpfiInterval checked_unary(int (*fn)(mpfi_ptr, mpfi_srcptr), const MpfiInterval& a) {
    MpfiInterval r;
    fn(r.v(), a.v());
    r.check();
    return r;
  }
  __mpfi_struct s_;
};

// The scalar helpers interval_servo_loop.hpp asks for.
inline double mid_of(const MpfiInterval& v) {
  return v.mid();
}
inline void mark_undefined_for(const MpfiInterval&) {
  mpfi_undefined_flag = true;
}
inline MpfiInterval sq(const MpfiInterval& v) {
  return square(v);
}
inline MpfiInterval atan_t(const MpfiInterval& v) {
  return atan(v);
}

}  // namespace slvs::inline checker

namespace Eigen {
template <>
struct NumTraits<slvs::MpfiInterval> : slvs::IntervalNumTraits<slvs::MpfiInterval, 4, 100, 150> {};
}  // namespace Eigen
