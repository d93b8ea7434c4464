// FastInterval: Boost.Interval arithmetic inlined, without rounding-mode switches.
//
// Contract: every operation must run inside a RoundingGuard (rounding upward), in a translation
// unit compiled with -frounding-math (else the compiler may fold constant bounds in
// round-to-nearest). The analysis library's sources that include this header are compiled so
// (analysis/CMakeLists.txt); do not include it elsewhere. Interval (interval.hpp) is the safe
// public type; conversions between the two are exact.
//
// Each operation checks its result: a division by an interval holding 0, the square root of an
// interval below 0, or a non-finite bound sets interval_undefined() and returns the whole line.
#pragma once

#include <cmath>
#include <limits>

#include <slvs/verify/interval.hpp>
#include <slvs/verify/interval_num_traits.hpp>

namespace slvs::inline verify {

class FastInterval {
 public:
  using Raw = interval_detail::Raw;

  FastInterval() : v_(0.0) {}
  FastInterval(double v) : v_(v) {}                         // NOLINT
  FastInterval(int v) : v_(double(v)) {}                    // NOLINT
  FastInterval(double lo, double hi) : v_(lo, hi, true) {}  // caller guarantees lo <= hi
  explicit FastInterval(const Raw& r) : v_(r) { check(); }
  FastInterval(const Interval& i) : v_(i.lower(), i.upper(), true) {}  // NOLINT
  Interval to_interval() const {
    Interval i;
    i.lo_ = v_.lower();
    i.hi_ = v_.upper();
    return i;
  }

  static FastInterval whole() {
    return FastInterval(-std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::infinity());
  }

  double lower() const { return v_.lower(); }
  double upper() const { return v_.upper(); }
  const Raw& raw() const { return v_; }
  double mid() const { return 0.5 * v_.lower() + 0.5 * v_.upper(); }  // any point inside will do
  double mag() const { return std::max(std::abs(v_.lower()), std::abs(v_.upper())); }
  bool contains_zero() const { return v_.lower() <= 0.0 && 0.0 <= v_.upper(); }

  FastInterval& operator+=(const FastInterval& o) { return *this = *this + o; }
  FastInterval& operator-=(const FastInterval& o) { return *this = *this - o; }
  FastInterval& operator*=(const FastInterval& o) { return *this = *this * o; }
  FastInterval& operator/=(const FastInterval& o) { return *this = *this / o; }

  friend FastInterval operator+(const FastInterval& a, const FastInterval& b) {
    return FastInterval(a.v_ + b.v_);
  }
  friend FastInterval operator-(const FastInterval& a, const FastInterval& b) {
    return FastInterval(a.v_ - b.v_);
  }
  friend FastInterval operator*(const FastInterval& a, const FastInterval& b) {
    return FastInterval(a.v_ * b.v_);
  }
  friend FastInterval operator/(const FastInterval& a, const FastInterval& b) {
    if (!(b.v_.lower() > 0.0 || b.v_.upper() < 0.0))
      return undefined("division by an interval holding 0");
    return FastInterval(a.v_ / b.v_);
  }
  friend FastInterval operator-(const FastInterval& a) { return FastInterval(-a.v_); }
  // Identity of the bounds (not a numeric comparison: Eigen's generic code asks it of constants).
  friend bool operator==(const FastInterval& a, const FastInterval& b) {
    return a.lower() == b.lower() && a.upper() == b.upper();
  }
  friend bool operator!=(const FastInterval& a, const FastInterval& b) { return !(a == b); }
  friend FastInterval operator+(const FastInterval& a) { return a; }
  friend FastInterval sqrt(const FastInterval& a) {
    if (a.v_.upper() < 0.0) return undefined("square root of a negative interval");
    return FastInterval(boost::numeric::sqrt(a.v_));
  }
  friend FastInterval square(const FastInterval& a) {
    return FastInterval(boost::numeric::square(a.v_));
  }
  friend FastInterval abs(const FastInterval& a) { return FastInterval(boost::numeric::abs(a.v_)); }
  friend FastInterval hull(const FastInterval& a, const FastInterval& b) {
    return FastInterval(boost::numeric::hull(a.v_, b.v_));
  }
  // Intersection of two enclosures of the same quantity; disjoint ones mean a bug or an undefined
  // computation upstream: flagged.
  friend FastInterval intersect(const FastInterval& a, const FastInterval& b) {
    const double lo = std::max(a.lower(), b.lower()), hi = std::min(a.upper(), b.upper());
    if (!(lo <= hi)) return undefined("disjoint intersection");
    return FastInterval(lo, hi);
  }

 private:
  static FastInterval undefined(const char* why) {
    interval_mark_undefined(why);
    return whole();
  }
  void check() {
    if (!(std::isfinite(v_.lower()) && std::isfinite(v_.upper()))) {
      interval_mark_undefined("non-finite bound");
      v_ = Raw::whole();
    }
  }
  Raw v_;
};

inline bool certainly_positive(const FastInterval& a) {
  return a.lower() > 0.0;
}
inline bool certainly_negative(const FastInterval& a) {
  return a.upper() < 0.0;
}

}  // namespace slvs::inline verify

namespace Eigen {
template <>
struct NumTraits<slvs::FastInterval> : slvs::IntervalNumTraits<slvs::FastInterval, 2, 4, 8> {};
}  // namespace Eigen
