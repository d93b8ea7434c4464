// Out-of-line Interval arithmetic: each operation sets upward rounding for itself and runs the
// FastInterval (Boost.Interval) code. Compiled with -frounding-math (analysis/CMakeLists.txt).
#include <slvs/verify/interval.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ostream>
#include <stdexcept>
#include <string>

#include <slvs/verify/interval_fast.hpp>

namespace slvs::inline verify {

void interval_mark_undefined(const char* why) {
  interval_detail::undefined_flag = true;
  static const bool debug = std::getenv("SLVS_INTERVAL_DEBUG") != nullptr;
  if (debug) std::fprintf(stderr, "interval undefined: %s\n", why);
}

std::string directed_rounding_self_test() {
  volatile double one = 1.0, three = 3.0;  // not constants the compiler could fold
  {
    RoundingGuard guard;
    const FastInterval third = FastInterval(one) / FastInterval(three);
    if (!(third.lower() < third.upper()))
      return "FastInterval: 1/3 is not enclosed strictly (upward rounding not honoured)";
    const FastInterval back = third * FastInterval(three);
    if (!(back.lower() < 1.0 && back.upper() > 1.0))
      return "FastInterval: (1/3) * 3 does not enclose 1 strictly (upward rounding not honoured)";
  }
  const Interval third = Interval(one) / Interval(three);
  if (!(third.lower() < third.upper()))
    return "Interval: 1/3 is not enclosed strictly (directed rounding not honoured)";
  return "";
}

namespace {

template <class Op>
Interval apply(Op op) {
  RoundingGuard guard;
  return op().to_interval();
}

}  // namespace

Interval::Interval(double lo, double hi) : lo_(lo), hi_(hi) {
  if (!(lo <= hi))
    throw std::invalid_argument("Interval: lower bound " + std::to_string(lo) +
                                " is not <= upper bound " + std::to_string(hi));
}

Interval Interval::whole() {
  return FastInterval::whole().to_interval();
}

Interval Interval::hull_of(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) throw std::invalid_argument("Interval::hull_of: NaN");
  return Interval(std::min(a, b), std::max(a, b));
}

double Interval::mid() const {
  if (!std::isfinite(lo_) || !std::isfinite(hi_)) return lo_ == -hi_ ? 0.0 : 0.5 * (lo_ + hi_);
  const double m = 0.5 * lo_ + 0.5 * hi_;
  return std::min(std::max(m, lo_), hi_);
}

double Interval::width() const {
  RoundingGuard guard;
  return hi_ - lo_;
}

double Interval::mag() const {
  return std::max(std::abs(lo_), std::abs(hi_));
}

double Interval::mig() const {
  if (contains_zero()) return 0.0;
  return std::min(std::abs(lo_), std::abs(hi_));
}

bool Interval::is_finite() const {
  return std::isfinite(lo_) && std::isfinite(hi_);
}

Interval& Interval::operator+=(const Interval& o) {
  return *this = *this + o;
}
Interval& Interval::operator-=(const Interval& o) {
  return *this = *this - o;
}
Interval& Interval::operator*=(const Interval& o) {
  return *this = *this * o;
}
Interval& Interval::operator/=(const Interval& o) {
  return *this = *this / o;
}

Interval operator+(const Interval& a, const Interval& b) {
  return apply([&] { return FastInterval(a) + FastInterval(b); });
}
Interval operator-(const Interval& a, const Interval& b) {
  return apply([&] { return FastInterval(a) - FastInterval(b); });
}
Interval operator*(const Interval& a, const Interval& b) {
  return apply([&] { return FastInterval(a) * FastInterval(b); });
}
Interval operator/(const Interval& a, const Interval& b) {
  return apply([&] { return FastInterval(a) / FastInterval(b); });
}
Interval operator-(const Interval& a) {
  return Interval(-a.upper(), -a.lower());
}
Interval sqrt(const Interval& a) {
  return apply([&] { return sqrt(FastInterval(a)); });
}
Interval square(const Interval& a) {
  return apply([&] { return square(FastInterval(a)); });
}
Interval pow(const Interval& a, int n) {
  if (n < 0) return Interval(1.0) / pow(a, -n);
  if (n == 0) return Interval(1.0);
  RoundingGuard guard;
  // Even powers: square first, which is tight around 0; then monotone multiplications.
  FastInterval base(a), result(1.0);
  if (n % 2 == 0) {
    base = square(base);
    n /= 2;
  }
  // Odd power of a (or any power of a non-negative base): x -> x^n is monotone.
  if (base.lower() >= 0.0 || n % 2 == 1) {
    FastInterval lo(base.lower()), hi(base.upper());
    FastInterval plo(1.0), phi(1.0);
    for (int i = 0; i < n; ++i) plo = plo * lo, phi = phi * hi;
    return FastInterval(plo.lower(), phi.upper()).to_interval();
  }
  for (int i = 0; i < n; ++i) result = result * base;
  return result.to_interval();
}
Interval abs(const Interval& a) {
  if (a.lower() >= 0.0) return a;
  if (a.upper() <= 0.0) return -a;
  return Interval(0.0, std::max(-a.lower(), a.upper()));
}
Interval hull(const Interval& a, const Interval& b) {
  return Interval(std::min(a.lower(), b.lower()), std::max(a.upper(), b.upper()));
}
Interval intersect(const Interval& a, const Interval& b) {
  const double lo = std::max(a.lower(), b.lower()), hi = std::min(a.upper(), b.upper());
  if (!(lo <= hi)) {
    interval_mark_undefined("disjoint intersection");
    return Interval::whole();
  }
  return Interval(lo, hi);
}
Interval min(const Interval& a, const Interval& b) {
  return Interval(std::min(a.lower(), b.lower()), std::min(a.upper(), b.upper()));
}
Interval max(const Interval& a, const Interval& b) {
  return Interval(std::max(a.lower(), b.lower()), std::max(a.upper(), b.upper()));
}

std::ostream& operator<<(std::ostream& os, const Interval& a) {
  return os << '[' << a.lower() << ", " << a.upper() << ']';
}

}  // namespace slvs::inline verify
