// Interval arithmetic with outward rounding, for proofs (docs/certify.md).
//
// Two types share Boost.Interval's correctly rounded + - * / and sqrt
// (boost::numeric::interval<double> with rounded_arith_opp: every bound is computed with the
// FPU rounding upward, lower bounds as -((-a) op b)):
//
//   Interval      the public type. Every operation is out of line (interval.cpp, compiled with
//                 -frounding-math so that no bound is constant-folded in round-to-nearest) and
//                 sets the rounding mode itself: safe in any code, in any rounding mode.
//   FastInterval  (interval_fast.hpp) the same arithmetic inlined, without switching the rounding
//                 mode: only valid inside a RoundingGuard, in translation units compiled with
//                 -frounding-math (the analysis library's). The servo evaluation uses it.
//
// No transcendental function is provided: none has a rigorous enclosure here. Comparisons are
// not operators (an uncertain comparison has no answer): use certainly_* / possibly_*.
//
// Undefined operations. A division by an interval that holds 0, a square root of an interval
// entirely below 0, or any non-finite bound sets a thread-local flag (interval_undefined()); a
// computation whose flag is set proves nothing. The result is then the whole line, so nothing
// silently narrows.
#pragma once

#include <Eigen/Core>
#include <boost/numeric/interval.hpp>
#include <cfenv>
#include <iosfwd>
#include <slvs/verify/interval_num_traits.hpp>
#include <string>

namespace slvs::inline verify {

namespace interval_detail {
namespace bil = boost::numeric::interval_lib;
// Bounds computed in the current rounding mode, which must be upward (RoundingGuard).
using Raw =
    boost::numeric::interval<double,
                             bil::policies<bil::save_state_nothing<bil::rounded_arith_opp<double>>,
                                           bil::checking_base<double>>>;
inline thread_local bool undefined_flag = false;
}  // namespace interval_detail

// Sets the flag (out of line; with SLVS_INTERVAL_DEBUG set in the environment, prints why).
void interval_mark_undefined(const char* why);

// True when an interval operation on this thread was undefined since the last clear.
inline bool interval_undefined() {
  return interval_detail::undefined_flag;
}
inline void clear_interval_undefined() {
  interval_detail::undefined_flag = false;
}

// Sets the rounding mode upward for its scope (what FastInterval assumes) and restores the
// previous mode. Nests; cheap when the mode is already upward.
// Before any proof, on the thread that will compute: inside a RoundingGuard, 1/3 in
// FastInterval (the certifier's arithmetic) must be a strict enclosure, and (1/3) * 3 an
// enclosure of 1 that is not a point; the same through Interval. Both fail if the rounding mode
// is not honoured (a thread that ignores fesetround, or bounds folded in round-to-nearest).
// Returns "" or why not.
std::string directed_rounding_self_test();

class RoundingGuard {
 public:
  RoundingGuard() : saved_(std::fegetround()) {
    if (saved_ != FE_UPWARD) std::fesetround(FE_UPWARD);
  }
  ~RoundingGuard() {
    if (saved_ != FE_UPWARD) std::fesetround(saved_);
  }
  RoundingGuard(const RoundingGuard&) = delete;
  RoundingGuard& operator=(const RoundingGuard&) = delete;

 private:
  int saved_;
};

class Interval {
 public:
  Interval() = default;                   // [0, 0]
  Interval(double v) : lo_(v), hi_(v) {}  // NOLINT: a point (exact)
  // [lo, hi]; throws std::invalid_argument unless lo <= hi (NaN refused).
  Interval(double lo, double hi);
  static Interval whole();
  // Smallest interval holding both numbers.
  static Interval hull_of(double a, double b);

  double lower() const { return lo_; }
  double upper() const { return hi_; }
  // Midpoint (rounded to nearest; inside the interval), width (rounded up), magnitude max |x|,
  // mignitude min |x|.
  double mid() const;
  double width() const;
  double mag() const;
  double mig() const;
  bool contains(double v) const { return lo_ <= v && v <= hi_; }
  bool contains(const Interval& o) const { return lo_ <= o.lo_ && o.hi_ <= hi_; }
  bool contains_zero() const { return lo_ <= 0.0 && 0.0 <= hi_; }
  bool is_finite() const;

  Interval& operator+=(const Interval& o);
  Interval& operator-=(const Interval& o);
  Interval& operator*=(const Interval& o);
  Interval& operator/=(const Interval& o);

 private:
  friend class FastInterval;
  double lo_ = 0.0, hi_ = 0.0;
};

Interval operator+(const Interval& a, const Interval& b);
Interval operator-(const Interval& a, const Interval& b);
Interval operator*(const Interval& a, const Interval& b);
Interval operator/(const Interval& a, const Interval& b);
Interval operator-(const Interval& a);
inline Interval operator+(const Interval& a) {
  return a;
}
Interval sqrt(const Interval& a);
Interval square(const Interval& a);      // tight: [0, ...] when a holds 0
Interval pow(const Interval& a, int n);  // integer power, tight
Interval abs(const Interval& a);
// Hull and intersection. intersect() of disjoint intervals sets the undefined flag.
Interval hull(const Interval& a, const Interval& b);
Interval intersect(const Interval& a, const Interval& b);
Interval min(const Interval& a, const Interval& b);
Interval max(const Interval& a, const Interval& b);

inline bool certainly_less(const Interval& a, const Interval& b) {
  return a.upper() < b.lower();
}
inline bool certainly_greater(const Interval& a, const Interval& b) {
  return a.lower() > b.upper();
}
inline bool certainly_positive(const Interval& a) {
  return a.lower() > 0.0;
}
inline bool certainly_negative(const Interval& a) {
  return a.upper() < 0.0;
}
inline bool possibly_zero(const Interval& a) {
  return a.contains_zero();
}

std::ostream& operator<<(std::ostream& os, const Interval& a);

using IntervalVector = Eigen::Matrix<Interval, Eigen::Dynamic, 1>;
using IntervalMatrix = Eigen::Matrix<Interval, Eigen::Dynamic, Eigen::Dynamic>;

}  // namespace slvs::inline verify

namespace Eigen {
template <>
struct NumTraits<slvs::Interval> : slvs::IntervalNumTraits<slvs::Interval, 2, 20, 30> {};
}  // namespace Eigen
