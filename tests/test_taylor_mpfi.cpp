// The Taylor-model algebra over MPFI intervals (the independent checker's instantiation,
// analysis/mpfi_check.cpp): enclosure of sampled values for first- and second-order models, the
// order of their remainders, and undefined operations flagged by MPFI's flag. Compiled without
// -frounding-math: MPFI rounds every bound itself.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <slvs/analysis/interval_taylor.hpp>
#include <slvs/analysis/interval_taylor2.hpp>
#include <slvs/analysis/mpfi_interval.hpp>

namespace slvs {

using MI = MpfiInterval;
using MTM1 = TaylorModel<4, MI>;
using MTM2 = TaylorModel2<4, MI>;

// What the model code asks of the checker's scalars (found by argument-dependent lookup).
[[maybe_unused]] static MTM1 atan_of(const MTM1& a) {
  return MTM1::atan_with(a, atan(a.c));
}
[[maybe_unused]] static MTM2 atan_of(const MTM2& a) {
  return MTM2::atan_with(a, atan(a.c));
}

namespace {

double atan_of(double x) {
  return std::atan(x);
}

// As in test_taylor.cpp: zero-free on the boxes used (|x|, |y| <= 0.3).
template <class T>
T test_function(const T& x, const T& y) {
  using std::sqrt;
  return (T(1.0) + x * y) / (T(2.0) + y - x) * sqrt(T(3.0) + x - T(0.5) * y * y) +
         atan_of(T(0.5) + x - y);
}

template <class T>
T symbol(double lo, double hi, int k) {
  return T::variable(MI(lo, hi), k);
}

template <class T>
void expect_encloses_samples(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const double w = 0.3 * u(rng), cx = 0.3 * (2 * u(rng) - 1) * (1 - w), cy = 0.2 * (u(rng) - 0.5);
    clear_mpfi_undefined();
    const T f = test_function(symbol<T>(cx - w, cx + w, 0), symbol<T>(cy - w, cy + w, 2));
    ASSERT_FALSE(mpfi_undefined()) << "box " << trial;
    const MI range = f.range();
    for (int k = 0; k < 40; ++k) {
      const double x = cx + w * (2 * u(rng) - 1), y = cy + w * (2 * u(rng) - 1);
      const double v = test_function(x, y);
      // v is the double evaluation (within 1e-14 of the exact value here).
      EXPECT_LE(range.lower() - 1e-14, v) << "box " << trial;
      EXPECT_GE(range.upper() + 1e-14, v) << "box " << trial;
    }
  }
}

TEST(TaylorModelMpfi, FirstOrderEnclosesEverySampleOnRandomBoxes) {
  expect_encloses_samples<MTM1>(11);
}

TEST(TaylorModelMpfi, SecondOrderEnclosesEverySampleOnRandomBoxes) {
  expect_encloses_samples<MTM2>(12);
}

// Halving the box divides the second-order remainder by about 8, the first-order one by 4.
TEST(TaylorModelMpfi, RemaindersHaveTheirOrder) {
  double r1_prev = 0, r2_prev = 0;
  for (int i = 0; i < 5; ++i) {
    const double w = 0.2 * std::ldexp(1.0, -i);
    const MTM2 f2 = test_function(symbol<MTM2>(-w, w, 0), symbol<MTM2>(0.1 - w, 0.1 + w, 1));
    const MTM1 f1 = test_function(symbol<MTM1>(-w, w, 0), symbol<MTM1>(0.1 - w, 0.1 + w, 1));
    const double r2 = f2.r.mag(), r1 = f1.r.mag();
    if (i > 0) {
      EXPECT_LT(r2 / r2_prev, 0.16) << "w = " << w;
      EXPECT_GT(r2 / r2_prev, 0.09) << "w = " << w;
      EXPECT_LT(r1 / r1_prev, 0.30) << "w = " << w;
    }
    r1_prev = r1, r2_prev = r2;
  }
  EXPECT_LT(r2_prev, 0.02 * r1_prev);
}

TEST(TaylorModelMpfi, UndefinedOperationsAreFlagged) {
  const MTM1 x = symbol<MTM1>(-0.5, 1.0, 0);
  for (int order = 1; order <= 2; ++order) {
    clear_mpfi_undefined();
    if (order == 1)
      (void)reciprocal(x);
    else
      (void)reciprocal(symbol<MTM2>(-0.5, 1.0, 0));
    EXPECT_TRUE(mpfi_undefined()) << "order " << order;
  }
  clear_mpfi_undefined();
  (void)sqrt(x - MTM1(2.0));
  EXPECT_TRUE(mpfi_undefined());
  clear_mpfi_undefined();
  (void)sqrt(x + MTM1(1.0));
  EXPECT_FALSE(mpfi_undefined());
}

}  // namespace
}  // namespace slvs
