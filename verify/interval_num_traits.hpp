// Eigen::NumTraits for the interval-like scalars of analysis/ (Interval, FastInterval,
// TaylorModel, MpfiInterval): each is a real, signed, non-integer scalar whose constants are the
// double ones, enclosed; only the cost estimates differ. Eigen glue only, no arithmetic.
#pragma once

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
