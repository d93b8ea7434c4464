// Taylor models (verify/interval_taylor.hpp, interval_taylor2.hpp): enclosure of sampled
// values, the order of the remainder, exactness on polynomials, undefined operations; over
// FastInterval (the certifier's) and over MPFI (the independent checker's, check_certificate.cpp).
// Compiled with -frounding-math (tests/CMakeLists.txt), as their users are.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <type_traits>

#include <slvs/checker/mpfi_interval.hpp>
#include <slvs/verify/interval_taylor.hpp>
#include <slvs/verify/interval_taylor2.hpp>

namespace slvs {
namespace {

using FI = FastInterval;
using TM1 = TaylorModel<4>;
using TM2 = TaylorModel2<4>;
using MI = MpfiInterval;
using MTM1 = TaylorModel<4, MI>;
using MTM2 = TaylorModel2<4, MI>;

double atan_of(double x) {
  return std::atan(x);
}
// atan with a rigorous enclosure at the centre: MPFI's, or std::atan (within 1 ulp) widened by
// 4 ulp at a point centre.
template <class T>
T atan_of(const T& a) {
  using I = typename T::FI;
  if constexpr (std::is_same_v<I, MpfiInterval>) return T::atan_with(a, atan(a.c));  // MPFI's
  const double m = a.c.mid();
  const double v = std::atan(m), u = 4.0 * std::abs(v) * 2.3e-16 + 1e-300;
  return T::atan_with(a, a.c.lower() == a.c.upper() ? I(v - u, v + u) : I::whole());
}

// A rational function with a square root and an atan, of two variables, zero-free on the boxes
// used below (|x|, |y| <= 0.3).
template <class T>
T test_function(const T& x, const T& y) {
  using std::sqrt;
  return (T(1.0) + x * y) / (T(2.0) + y - x) * sqrt(T(3.0) + x - T(0.5) * y * y) +
         atan_of(T(0.5) + x - y);
}

template <class T>
T symbol(double lo, double hi, int k) {
  return T::variable(typename T::FI(lo, hi), k);
}

TEST(TaylorModel2, EnclosesEverySampleOnRandomBoxes) {
  RoundingGuard guard;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double w = 0.3 * u(rng), cx = 0.3 * (2 * u(rng) - 1) * (1 - w), cy = 0.2 * (u(rng) - 0.5);
    const TM2 f = test_function(symbol<TM2>(cx - w, cx + w, 0), symbol<TM2>(cy - w, cy + w, 2));
    const FI range = f.range();
    for (int k = 0; k < 50; ++k) {
      const double x = cx + w * (2 * u(rng) - 1), y = cy + w * (2 * u(rng) - 1);
      const double v = test_function(x, y);
      EXPECT_LE(range.lower(), v) << "box " << trial;
      EXPECT_GE(range.upper(), v) << "box " << trial;
      // The model itself (its polynomial at the normalised point plus r) encloses v.
      const double tx = (x - cx) / w, ty = (y - cy) / w;
      FI poly = f.c + f.g[0] * FI(tx) + f.g[2] * FI(ty) + f.h[TM2::index(0, 0)] * FI(tx * tx) +
                f.h[TM2::index(0, 2)] * FI(tx * ty) + f.h[TM2::index(2, 2)] * FI(ty * ty) + f.r;
      // tx, ty are rounded: widen by what that moves the polynomial (|coefficients| * 1e-15).
      poly = poly + FI(-1e-12, 1e-12);
      EXPECT_LE(poly.lower(), v) << "box " << trial;
      EXPECT_GE(poly.upper(), v) << "box " << trial;
    }
  }
}

// 1/x, sqrt(x) and atan(x) of one symbol: the remainder is the only enclosure of the cubic
// rest, so it must hold f(x) - (c + g t + h t^2) at every sample, and not be much wider.
TEST(TaylorModel2, ElementaryFunctionsEncloseTheirCubicRest) {
  RoundingGuard guard;
  struct Case {
    const char* name;
    double lo, hi;
    TM2 (*model)(const TM2&);
    double (*value)(double);
  };
  const Case cases[] = {
      {"1/x", 0.8, 1.6, [](const TM2& x) { return reciprocal(x); }, [](double x) { return 1 / x; }},
      {"1/x<0", -2.0, -0.5, [](const TM2& x) { return reciprocal(x); },
       [](double x) { return 1 / x; }},
      {"sqrt", 0.8, 1.6, [](const TM2& x) { return sqrt(x); },
       [](double x) { return std::sqrt(x); }},
      {"atan", -0.2, 0.6, [](const TM2& x) { return atan_of(x); },
       [](double x) { return std::atan(x); }},
  };
  for (const Case& cs : cases) {
    const TM2 x = symbol<TM2>(cs.lo, cs.hi, 1);
    const TM2 f = cs.model(x);
    const double m = 0.5 * (cs.lo + cs.hi), h = 0.5 * (cs.hi - cs.lo);
    double worst = 0.0;
    for (int k = 0; k <= 400; ++k) {
      const double t = -1.0 + k / 200.0;
      const double rest = cs.value(m + h * t) -
                          (f.c.mid() + f.g[1].mid() * t + f.h[TM2::index(1, 1)].mid() * t * t);
      worst = std::max(worst, std::abs(rest));
      EXPECT_LE(f.r.lower() - 1e-12, rest) << cs.name << " t = " << t;
      EXPECT_GE(f.r.upper() + 1e-12, rest) << cs.name << " t = " << t;
    }
    EXPECT_GT(worst, 1e-4) << cs.name;  // a real cubic rest, not rounding
    EXPECT_LT(f.r.mag(), 4.0 * worst) << cs.name;
  }
}

// The remainder of a second-order model is cubic in the box width, a first-order one's
// quadratic: halving the box divides them by about 8 and 4.
template <class T1, class T2>
void expect_remainder_orders() {
  double r1_prev = 0, r2_prev = 0;
  for (int i = 0; i < 5; ++i) {
    const double w = 0.2 * std::ldexp(1.0, -i);
    const T2 f2 = test_function(symbol<T2>(-w, w, 0), symbol<T2>(0.1 - w, 0.1 + w, 1));
    const T1 f1 = test_function(symbol<T1>(-w, w, 0), symbol<T1>(0.1 - w, 0.1 + w, 1));
    const double r2 = f2.r.mag(), r1 = f1.r.mag();
    if (i > 0) {
      EXPECT_LT(r2 / r2_prev, 0.16) << "w = " << w;  // cubic: 1/8
      EXPECT_GT(r2 / r2_prev, 0.09) << "w = " << w;
      EXPECT_LT(r1 / r1_prev, 0.30) << "w = " << w;  // quadratic: 1/4
    }
    r1_prev = r1, r2_prev = r2;
  }
  // At w = 0.0125 the second-order remainder is far below the first-order one.
  EXPECT_LT(r2_prev, 0.02 * r1_prev);
}

TEST(TaylorModel2, RemainderIsCubicInTheBoxWidth) {
  RoundingGuard guard;
  expect_remainder_orders<TM1, TM2>();
}

TEST(TaylorModel2, QuadraticPolynomialsAreExact) {
  RoundingGuard guard;
  const TM2 x = symbol<TM2>(1.0, 3.0, 0), y = symbol<TM2>(-1.0, 1.0, 1);
  // (x)(2 + y) - x^2 with x = 2 + t0, y = t1: (2 + t0)(2 + t1) - (2 + t0)^2 = 2 t1 + t0 t1 - 2 t0
  // - t0^2.
  const TM2 f = x * (TM2(2.0) + y) - square(x);
  EXPECT_EQ(f.r.mag(), 0.0);
  EXPECT_NEAR(f.c.mid(), 0.0, 1e-15);
  EXPECT_NEAR(f.g[0].mid(), -2.0, 1e-15);
  EXPECT_NEAR(f.g[1].mid(), 2.0, 1e-15);
  EXPECT_NEAR(f.h[TM2::index(0, 0)].mid(), -1.0, 1e-15);
  EXPECT_NEAR(f.h[TM2::index(0, 1)].mid(), 1.0, 1e-15);
  EXPECT_NEAR(f.h[TM2::index(1, 1)].mid(), 0.0, 1e-15);
}

// Over x = [-0.5, 1]: 1/x and sqrt(x - 2) raise the undefined flag of T's bounds, sqrt(x + 1)
// does not (`clear` and `flagged`: that flag).
template <class T>
void expect_undefined_flags(void (*clear)(), bool (*flagged)()) {
  const T x = symbol<T>(-0.5, 1.0, 0);
  clear();
  (void)reciprocal(x);
  EXPECT_TRUE(flagged());
  clear();
  (void)sqrt(x - T(2.0));
  EXPECT_TRUE(flagged());
  clear();
  (void)sqrt(x + T(1.0));
  EXPECT_FALSE(flagged());
}

TEST(TaylorModel2, UndefinedOperationsAreFlagged) {
  RoundingGuard guard;
  expect_undefined_flags<TM2>(clear_interval_undefined, interval_undefined);
}

// ---- over MPFI (no RoundingGuard needed: MPFI rounds every bound itself) -----------------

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

TEST(TaylorModelMpfi, RemaindersHaveTheirOrder) {
  expect_remainder_orders<MTM1, MTM2>();
}

TEST(TaylorModelMpfi, UndefinedOperationsAreFlagged) {
  {
    SCOPED_TRACE("order 1");
    expect_undefined_flags<MTM1>(clear_mpfi_undefined, mpfi_undefined);
  }
  SCOPED_TRACE("order 2");
  expect_undefined_flags<MTM2>(clear_mpfi_undefined, mpfi_undefined);
}

}  // namespace
}  // namespace slvs
