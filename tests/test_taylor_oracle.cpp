// Oracle for the Taylor-model algebra shared by the certifier and the checker
// (verify/interval_taylor.hpp TaylorModel, verify/interval_taylor2.hpp TaylorModel2), over
// FastInterval (the certifier's, atan from rigorous_atan) and over MpfiInterval (the checker's,
// atan from MPFI), against MPFR at 256 bits.
//
// Random expressions of + - * / sqrt atan square (and negation) over 4 symbols, with point
// constants and WIDE constants (a constant term that is an interval of width up to 4: it stands
// for an unknown value in it, as the parameters' enclosures do in the certifier), on boxes from
// 1e-4 to 3 wide. A model is only judged when its evaluation was defined (no division by a
// range holding 0, no square root below 0: those return the whole line and set the undefined
// flag, which is the algebra's documented answer). At sample points of the box (its corners, its
// centre and random points) and sample values of every wide constant (its ends and random
// values), the value of the expression is computed with MPFR (256-bit mantissas, round to
// nearest) and must lie
//   (1) in the model's range enclosure range(), and
//   (2) in the model's own polynomial at the normalised point, c + sum g_k t_k
//       (+ sum H_kl t_k t_l) + r, t_k = (z_k - m_k) / h_k, evaluated in MPFI at 256 bits.
// Sample points where the exact expression is undefined (a square root of a negative number) are
// skipped and counted: the algebra's sqrt of a range that crosses 0 with its centre above 0
// encloses sqrt over the range's non-negative part without setting the undefined flag (the
// domain-restricted semantics of FastInterval's sqrt; MpfiInterval's own sqrt flags any negative
// part), so such a model speaks only for the domain. Any other non-finite value (a division by
// an exact zero) is a failure.
// Slack: 1e-40 (1 + |value|), far above the rounding of the 256-bit MPFR value (about 1e-77
// relative per operation, over at most ~60 operations) and far below anything a double bound can
// get wrong (its ulps are 1e-16 relative). A failure is a soundness bug of the algebra, not a
// tolerance question. Checked to fail: dropping the cubic remainder of TaylorModel2's sqrt, taking
// its Lagrange factor at the centre instead of over the range, dropping the product of the
// deviations in TaylorModel's product, or using the midpoint of a wide constant in
// TaylorModel2's reciprocal each make these tests fail (on expressions of 2 to 6 nodes).
#include <gtest/gtest.h>

#include <mpfi.h>
#include <mpfr.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <slvs/checker/mpfi_interval.hpp>
#include <slvs/verify/interval_servo.hpp>
#include <slvs/verify/interval_taylor.hpp>
#include <slvs/verify/interval_taylor2.hpp>

namespace slvs {
namespace {

constexpr int kSymbols = 4;
constexpr mpfr_prec_t kBits = 256;
constexpr double kSlack = 1e-40;

// ---- MPFR reals (256 bits) --------------------------------------------------------------------

// Set when a square root met a negative argument: the point is outside the expression's domain.
// (A division by zero, or any other non-finite value, is not excused: the model claimed it away.)
inline thread_local bool real_sqrt_of_negative = false;

class Real {
 public:
  Real() { mpfr_init2(v_, kBits), mpfr_set_zero(v_, 1); }
  Real(double d) { mpfr_init2(v_, kBits), mpfr_set_d(v_, d, MPFR_RNDN); }  // exact
  Real(const Real& o) { mpfr_init2(v_, kBits), mpfr_set(v_, o.v_, MPFR_RNDN); }
  Real& operator=(const Real& o) {
    mpfr_set(v_, o.v_, MPFR_RNDN);
    return *this;
  }
  ~Real() { mpfr_clear(v_); }
  mpfr_srcptr get() const { return v_; }
  bool finite() const { return mpfr_number_p(v_) != 0; }
  double to_double() const { return mpfr_get_d(v_, MPFR_RNDN); }

#define SLVS_REAL_BINARY(op, fn)                          \
  friend Real operator op(const Real& a, const Real& b) { \
    Real r;                                               \
    fn(r.v_, a.v_, b.v_, MPFR_RNDN);                      \
    return r;                                             \
  }
  SLVS_REAL_BINARY(+, mpfr_add)
  SLVS_REAL_BINARY(-, mpfr_sub)
  SLVS_REAL_BINARY(*, mpfr_mul)
  SLVS_REAL_BINARY(/, mpfr_div)
#undef SLVS_REAL_BINARY
  friend Real operator-(const Real& a) {
    Real r;
    mpfr_neg(r.v_, a.v_, MPFR_RNDN);
    return r;
  }
  friend Real sqrt(const Real& a) {
    Real r;
    if (mpfr_sgn(a.v_) < 0) real_sqrt_of_negative = true;
    mpfr_sqrt(r.v_, a.v_, MPFR_RNDN);
    return r;
  }
  friend Real square(const Real& a) {
    Real r;
    mpfr_sqr(r.v_, a.v_, MPFR_RNDN);
    return r;
  }
  friend Real atan_of(const Real& a) {
    Real r;
    mpfr_atan(r.v_, a.v_, MPFR_RNDN);
    return r;
  }

 private:
  mpfr_t v_;
};

// True when lo - slack <= v <= hi + slack.
bool within(const Real& v, double lo, double hi) {
  if (!v.finite()) return false;
  const double slack = kSlack * (1.0 + std::abs(v.to_double()));
  return mpfr_cmp_d(v.get(), lo - slack) >= 0 && mpfr_cmp_d(v.get(), hi + slack) <= 0;
}

// ---- random expressions -------------------------------------------------------------------------

enum class Op { kVar, kConst, kWide, kAdd, kSub, kMul, kDiv, kSqrt, kAtan, kSquare, kNeg };

struct Node {
  Op op;
  int a = -1, b = -1;
  int index = 0;          // symbol (kVar) or wide constant (kWide)
  double lo = 0, hi = 0;  // kConst: lo; kWide: [lo, hi]
};

// How Expr::str writes each operation (the leaves are written by value): a binary operator
// between its two operands, a function (the negation too) before its parenthesised operand.
struct OpName {
  Op op;
  const char* name;
  int operands;
};
constexpr OpName kOpNames[] = {
    {Op::kAdd, "+", 2},     {Op::kSub, "-", 2},     {Op::kMul, "*", 2},         {Op::kDiv, "/", 2},
    {Op::kSqrt, "sqrt", 1}, {Op::kAtan, "atan", 1}, {Op::kSquare, "square", 1}, {Op::kNeg, "-", 1}};

const OpName& op_name(Op op) {
  return *std::find_if(std::begin(kOpNames), std::end(kOpNames),
                       [op](const OpName& o) { return o.op == op; });
}

struct Expr {
  std::vector<Node> nodes;
  int root = -1;
  int wide = 0;  // number of wide constants

  std::string str(int i) const {
    const Node& n = nodes[i];
    std::ostringstream o;
    o.precision(17);
    switch (n.op) {
      case Op::kVar:
        o << "z" << n.index;
        break;
      case Op::kConst:
        o << n.lo;
        break;
      case Op::kWide:
        o << "[" << n.lo << ", " << n.hi << "]";
        break;
      default: {
        const OpName& op = op_name(n.op);
        if (op.operands == 2)
          o << "(" << str(n.a) << " " << op.name << " " << str(n.b) << ")";
        else
          o << op.name << "(" << str(n.a) << ")";
      }
    }
    return o.str();
  }
};

class ExprGenerator {
 public:
  explicit ExprGenerator(unsigned seed) : rng_(seed) {}

  Expr make(int depth) {
    Expr e;
    e.root = node(e, depth);
    return e;
  }

 private:
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  int push(Expr& e, Node n) {
    e.nodes.push_back(n);
    return int(e.nodes.size()) - 1;
  }
  int leaf(Expr& e) {
    const int k = pick(8);
    if (k < 4) return push(e, {Op::kVar, -1, -1, pick(kSymbols)});
    if (k < 6) return push(e, {Op::kConst, -1, -1, 0, uniform(-3, 3)});
    const double c = uniform(-2, 2), w = std::exp(uniform(std::log(1e-3), std::log(2.0)));
    return push(e, {Op::kWide, -1, -1, e.wide++, c - w, c + w});
  }
  // A positive constant (point or wide) plus a square: a denominator or a square root argument
  // that is defined more often than a random one.
  int positive(Expr& e, int depth) {
    const int sq = push(e, {Op::kSquare, node(e, depth)});
    const double c = uniform(0.2, 3.0);
    const int k = pick(2) == 0 ? push(e, {Op::kConst, -1, -1, 0, c})
                               : push(e, {Op::kWide, -1, -1, e.wide++, c, c + uniform(0.0, 2.0)});
    return push(e, {Op::kAdd, k, sq});
  }
  int node(Expr& e, int depth) {
    if (depth <= 0 || pick(5) == 0) return leaf(e);
    switch (pick(10)) {
      case 0:
        return push(e, {Op::kAdd, node(e, depth - 1), node(e, depth - 1)});
      case 1:
        return push(e, {Op::kSub, node(e, depth - 1), node(e, depth - 1)});
      case 2:
      case 3:
        return push(e, {Op::kMul, node(e, depth - 1), node(e, depth - 1)});
      case 4: {
        const int a = node(e, depth - 1);
        const int b = pick(2) == 0 ? node(e, depth - 1) : positive(e, depth - 1);
        return push(e, {Op::kDiv, a, b});
      }
      case 5:
        return push(e, {Op::kSqrt, pick(2) == 0 ? node(e, depth - 1) : positive(e, depth - 1)});
      case 6:
      case 7:
        return push(e, {Op::kAtan, node(e, depth - 1)});
      case 8:
        return push(e, {Op::kSquare, node(e, depth - 1)});
      default:
        return push(e, {Op::kNeg, node(e, depth - 1)});
    }
  }
  std::mt19937 rng_;
};

// Evaluates node i with the leaves and atan given by `ops`.
template <class T, class Ops>
T evaluate(const Expr& e, int i, const Ops& ops) {
  using std::sqrt;
  const Node& n = e.nodes[i];
  switch (n.op) {
    case Op::kVar:
      return ops.variable(n.index);
    case Op::kConst:
      return T(n.lo);
    case Op::kWide:
      return ops.wide(n);
    case Op::kAdd:
      return evaluate<T>(e, n.a, ops) + evaluate<T>(e, n.b, ops);
    case Op::kSub:
      return evaluate<T>(e, n.a, ops) - evaluate<T>(e, n.b, ops);
    case Op::kMul:
      return evaluate<T>(e, n.a, ops) * evaluate<T>(e, n.b, ops);
    case Op::kDiv:
      return evaluate<T>(e, n.a, ops) / evaluate<T>(e, n.b, ops);
    case Op::kSqrt:
      return sqrt(evaluate<T>(e, n.a, ops));
    case Op::kAtan:
      return ops.arctan(evaluate<T>(e, n.a, ops));
    case Op::kSquare:
      return square(evaluate<T>(e, n.a, ops));
    case Op::kNeg:
      return -evaluate<T>(e, n.a, ops);
  }
  return T(0.0);
}

struct Box {
  double lo[kSymbols], hi[kSymbols];
};

// The value at a point z, with wide constant j at kappa[j].
struct RealOps {
  const std::vector<double>& z;
  const std::vector<double>& kappa;
  Real variable(int k) const { return Real(z[k]); }
  Real wide(const Node& n) const { return Real(kappa[n.index]); }
  Real arctan(const Real& a) const { return atan_of(a); }
};

// The Taylor model over the box, atan at the centre enclosed by the interval type's own
// rigorous atan (the certifier's rigorous_atan, MPFI's mpfi_atan).
template <class TM>
struct ModelOps {
  using I = typename TM::FI;
  const Box& box;
  TM variable(int k) const { return TM::variable(I(box.lo[k], box.hi[k]), k); }
  TM wide(const Node& n) const { return TM(I(n.lo, n.hi)); }
  TM arctan(const TM& a) const {
    if constexpr (std::is_same_v<I, MpfiInterval>) {
      return TM::atan_with(a, atan(a.c));
    } else {
      return TM::atan_with(a, I(rigorous_atan(a.c.to_interval())));
    }
  }
};

template <class TM>
constexpr bool kSecondOrder = requires(const TM& m) {
  m.h;
};

// Bounds of the model's polynomial at the normalised point of z, in MPFI at 256 bits.
template <class TM>
void polynomial_at(const TM& m, const Box& box, const std::vector<double>& z, double& lo,
                   double& hi) {
  mpfi_t acc, t[kSymbols], term, coef;
  mpfi_init2(acc, kBits), mpfi_init2(term, kBits), mpfi_init2(coef, kBits);
  for (int k = 0; k < kSymbols; ++k) {
    mpfi_init2(t[k], kBits);
    // z_k = m_k + h_k t_k with the model's variable(): m = the range's mid(), h its half-width.
    RoundingGuard guard;  // variable() computes h in FastInterval arithmetic
    const TM v = TM::variable(typename TM::FI(box.lo[k], box.hi[k]), k);
    mpfi_set_d(t[k], z[k]);
    mpfi_sub_d(t[k], t[k], v.c.lower());  // c of a variable is a point
    mpfi_div_d(t[k], t[k], v.g[k].lower());
  }
  auto add = [&](const auto& c, int k, int l) {  // acc += c t_k t_l (k, l < 0: no factor)
    mpfi_interv_d(coef, c.lower(), c.upper());
    mpfi_set(term, coef);
    if (k >= 0) mpfi_mul(term, term, t[k]);
    if (l >= 0) mpfi_mul(term, term, t[l]);
    mpfi_add(acc, acc, term);
  };
  mpfi_set_d(acc, 0.0);
  add(m.c, -1, -1);
  for (int k = 0; k < kSymbols; ++k) add(m.g[k], k, -1);
  if constexpr (kSecondOrder<TM>) {
    for (int k = 0; k < kSymbols; ++k)
      for (int l = k; l < kSymbols; ++l) add(m.h[TM::index(k, l)], k, l);
  }
  add(m.r, -1, -1);
  lo = mpfr_get_d(&acc->left, MPFR_RNDD);
  hi = mpfr_get_d(&acc->right, MPFR_RNDU);
  for (int k = 0; k < kSymbols; ++k) mpfi_clear(t[k]);
  mpfi_clear(acc), mpfi_clear(term), mpfi_clear(coef);
}

struct Failure {
  std::string expression, where;
  std::size_t nodes = 0;
};

struct OracleStats {
  int defined = 0, undefined = 0, samples = 0;
  int outside_domain = 0;  // samples where the exact value is undefined (sqrt of a negative)
  std::vector<Failure> failures;
};

template <class TM>
bool model_defined(const TM& m) {
  if constexpr (std::is_same_v<typename TM::FI, MpfiInterval>)
    return !mpfi_undefined() && std::isfinite(m.range().lower()) &&
           std::isfinite(m.range().upper());
  else
    return !interval_undefined() && std::isfinite(m.range().lower()) &&
           std::isfinite(m.range().upper());
}

template <class TM>
OracleStats run_oracle(unsigned seed, int expressions, int samples_per_expression) {
  ExprGenerator gen(seed);
  std::mt19937 rng(seed + 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  OracleStats stats;
  for (int trial = 0; trial < expressions; ++trial) {
    const Expr expr = gen.make(1 + trial % 5);
    Box box;
    for (int k = 0; k < kSymbols; ++k) {
      const double c = 2 * unit(rng) - 1;
      const double w = std::exp(std::log(1e-4) + unit(rng) * (std::log(3.0) - std::log(1e-4)));
      box.lo[k] = c - w / 2, box.hi[k] = c + w / 2;
    }
    TM model;
    bool defined;
    {
      RoundingGuard guard;  // FastInterval's contract (harmless for MPFI)
      clear_interval_undefined();
      clear_mpfi_undefined();
      model = evaluate<TM>(expr, expr.root, ModelOps<TM>{box});
      defined = model_defined(model);
    }
    if (!defined) {
      ++stats.undefined;
      continue;
    }
    ++stats.defined;
    double range_lo, range_hi;
    {
      RoundingGuard guard;
      range_lo = model.range().lower(), range_hi = model.range().upper();
    }
    std::vector<double> z(kSymbols), kappa(expr.wide);
    for (int s = 0; s < samples_per_expression; ++s) {
      // s = 0: the centre; s = 1 .. 16: the corners; then random points. The wide constants at
      // their ends alternately, then at random values.
      for (int k = 0; k < kSymbols; ++k) {
        const double a = s == 0 ? 0.5 : s <= 16 ? double(((s - 1) >> k) & 1) : unit(rng);
        z[k] = std::min(box.hi[k], std::max(box.lo[k], box.lo[k] + a * (box.hi[k] - box.lo[k])));
      }
      for (const Node& n : expr.nodes) {
        if (n.op != Op::kWide) continue;
        const double a = s < 2 ? double(s) : s <= 16 ? double(((s + n.index) >> 1) & 1) : unit(rng);
        kappa[n.index] = std::min(n.hi, std::max(n.lo, n.lo + a * (n.hi - n.lo)));
      }
      real_sqrt_of_negative = false;
      const Real value = evaluate<Real>(expr, expr.root, RealOps{z, kappa});
      if (real_sqrt_of_negative) {  // outside the expression's domain: nothing to enclose
        ++stats.outside_domain;
        continue;
      }
      double poly_lo, poly_hi;
      polynomial_at(model, box, z, poly_lo, poly_hi);
      ++stats.samples;
      const bool in_range = within(value, range_lo, range_hi);
      const bool in_poly = within(value, poly_lo, poly_hi);
      if (!in_range || !in_poly) {
        std::ostringstream where;
        where.precision(17);
        where << (in_range ? "" : "outside range() ") << (in_poly ? "" : "outside the polynomial ")
              << "value " << value.to_double() << " range [" << range_lo << ", " << range_hi
              << "] polynomial [" << poly_lo << ", " << poly_hi << "] at z =";
        for (double v : z) where << " " << v;
        where << ", wide constants at";
        for (double v : kappa) where << " " << v;
        where << "; box";
        for (int k = 0; k < kSymbols; ++k) where << " [" << box.lo[k] << ", " << box.hi[k] << "]";
        stats.failures.push_back({expr.str(expr.root), where.str(), expr.nodes.size()});
        break;  // one failure per expression is enough
      }
    }
  }
  return stats;
}

template <class TM>
void expect_sound(unsigned seed, const char* name) {
  const OracleStats st = run_oracle<TM>(seed, 3000, 40);
  // Enough defined models to mean something (the generator's guards make most of them so).
  EXPECT_GT(st.defined, 1500) << name << ": " << st.undefined << " undefined";
  if (!st.failures.empty()) {
    const Failure* smallest = &st.failures.front();
    for (const Failure& f : st.failures)
      if (f.nodes < smallest->nodes) smallest = &f;
    ADD_FAILURE() << name << ": " << st.failures.size() << " unsound models of " << st.defined
                  << "; the smallest (" << smallest->nodes << " nodes): " << smallest->expression
                  << "\n  " << smallest->where;
  }
  ::testing::Test::RecordProperty(std::string(name) + "_samples", std::to_string(st.samples));
  ::testing::Test::RecordProperty(std::string(name) + "_defined", std::to_string(st.defined));
  ::testing::Test::RecordProperty(std::string(name) + "_outside_domain",
                                  std::to_string(st.outside_domain));
}

TEST(TaylorOracle, FirstOrderOverFastIntervalEnclosesMpfr) {
  expect_sound<TaylorModel<kSymbols>>(101, "TaylorModel<FastInterval>");
}
TEST(TaylorOracle, SecondOrderOverFastIntervalEnclosesMpfr) {
  expect_sound<TaylorModel2<kSymbols>>(202, "TaylorModel2<FastInterval>");
}
TEST(TaylorOracle, FirstOrderOverMpfiEnclosesMpfr) {
  expect_sound<TaylorModel<kSymbols, MpfiInterval>>(303, "TaylorModel<MpfiInterval>");
}
TEST(TaylorOracle, SecondOrderOverMpfiEnclosesMpfr) {
  expect_sound<TaylorModel2<kSymbols, MpfiInterval>>(404, "TaylorModel2<MpfiInterval>");
}

// The certifier's atan enclosure itself (rigorous_atan, used for the centre above) against
// MPFR, from tiny to huge arguments.
TEST(TaylorOracle, RigorousAtanEnclosesMpfr) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    const double x = (unit(rng) < 0.5 ? -1 : 1) * std::exp(-30 + 60 * unit(rng));
    const Interval a = rigorous_atan(Interval(x));
    EXPECT_TRUE(within(atan_of(Real(x)), a.lower(), a.upper())) << "x = " << x;
    const double y = x * (1 + 0.5 * unit(rng));
    const Interval b = rigorous_atan(Interval(std::min(x, y), std::max(x, y)));
    EXPECT_TRUE(within(atan_of(Real(x)), b.lower(), b.upper())) << "x = " << x;
    EXPECT_TRUE(within(atan_of(Real(y)), b.lower(), b.upper())) << "y = " << y;
  }
}

}  // namespace
}  // namespace slvs
