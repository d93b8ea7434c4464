// Eigen::NumTraits for the interval-like scalars of verify/ and checker/ (Interval, FastInterval,
// TaylorModel, MpfiInterval): each is a real, signed, non-integer scalar whose constants are the
// double ones, enclosed; only the cost estimates differ. Eigen glue only, no arithmetic.
//
// Every interval header includes this one (directly or through interval_fast.hpp), so the guard
// below stops a -ffast-math build of any of them: interval bounds need IEEE semantics and
// directed rounding.
#pragma once

#ifdef __FAST_MATH__
#error \
    "slvs interval arithmetic needs IEEE semantics and directed rounding: do not build it with -ffast-math"
#endif

#include <Eigen/Core>
#include <limits>

namespace slvs::inline verify {

template <class T, int read_cost, int add_cost, int mul_cost>
struct IntervalNumTraits : Eigen::GenericNumTraits<double> {
  using Real = T;
  using NonInteger = T;
  using Nested = T;
  using Literal = T;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = read_cost,
    AddCost = add_cost,
    MulCost = mul_cost
  };
  static Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static Real dummy_precision() { return Real(1e-12); }
  static Real highest() { return Real(std::numeric_limits<double>::max()); }
  static Real lowest() { return Real(std::numeric_limits<double>::lowest()); }
  static int digits10() { return std::numeric_limits<double>::digits10; }
};

}  // namespace slvs::inline verify
