// The thin NLopt layer (solvers/nlopt_problem.hpp): known optima of small constrained problems,
// callback exceptions turned into clean errors, the best feasible point kept when the point
// NLopt returns is infeasible, budgets and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include <slvs/solvers/nlopt_problem.hpp>

namespace slvs::solvers {
namespace {

// Rosenbrock f = (1 - x)^2 + 100 (y - x^2)^2 on the unit disc x^2 + y^2 <= 1 (the constrained
// Rosenbrock problem of MATLAB's fmincon documentation: optimum near (0.7864, 0.6177),
// f = 0.04567). The unconstrained minimum (1, 1) is outside, so the constraint is active.
NloptProblem rosenbrock_on_disc(long* calls = nullptr) {
  NloptProblem p;
  p.lower = {-1.5, -1.5};
  p.upper = {1.5, 1.5};
  p.constraints = 1;
  p.feasibility_tolerance = 1e-10;
  p.function = [calls](const std::vector<double>& x, bool gradients, NloptEvaluation& out) {
    if (calls) ++*calls;
    const double a = 1 - x[0], b = x[1] - x[0] * x[0];
    out.f = a * a + 100 * b * b;
    out.c[0] = x[0] * x[0] + x[1] * x[1] - 1;
    if (gradients) {
      out.grad[0] = -2 * a - 400 * b * x[0];
      out.grad[1] = 200 * b;
      out.jac[0] = 2 * x[0];
      out.jac[1] = 2 * x[1];
    }
  };
  return p;
}

// Reference optimum: on the circle (cos t, sin t), minimise f(t) by golden section then Newton
// on f'(t) (central differences); accurate to ~1e-10 in t.
struct Reference {
  double x, y, f;
};
Reference reference_optimum() {
  auto f = [](double t) {
    const double x = std::cos(t), y = std::sin(t);
    return (1 - x) * (1 - x) + 100 * (y - x * x) * (y - x * x);
  };
  double lo = 0.3, hi = 1.2;
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int i = 0; i < 200; ++i) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    (f(a) < f(b) ? hi : lo) = (f(a) < f(b) ? b : a);
  }
  const double t = 0.5 * (lo + hi);
  return {std::cos(t), std::sin(t), f(t)};
}

// `algorithm` within `max_evaluations`, the other options left at their defaults.
NloptOptions budgeted(nlopt::algorithm algorithm, long max_evaluations) {
  NloptOptions o;
  o.algorithm = algorithm;
  o.max_evaluations = max_evaluations;
  return o;
}

// res is the reference optimum: each coordinate within tol_x, the value within tol_f.
void expect_reference_optimum(const NloptResult& res, double tol_x, double tol_f) {
  const Reference r = reference_optimum();
  EXPECT_NEAR(res.x[0], r.x, tol_x);
  EXPECT_NEAR(res.x[1], r.y, tol_x);
  EXPECT_NEAR(res.f, r.f, tol_f);
}

TEST(Nlopt, ReferenceOptimumIsTheDocumentedOne) {
  const Reference r = reference_optimum();
  EXPECT_NEAR(r.x, 0.7864, 1e-4);
  EXPECT_NEAR(r.y, 0.6177, 1e-4);
  EXPECT_NEAR(r.f, 0.04567, 1e-5);
}

TEST(Nlopt, CobylaFindsTheConstrainedRosenbrockOptimum) {
  NloptOptions o = budgeted(nlopt::LN_COBYLA, 20000);
  o.xtol_rel = 1e-10;
  const NloptResult res = minimise(rosenbrock_on_disc(), {0.0, 0.0}, o);
  ASSERT_TRUE(res.feasible);
  EXPECT_TRUE(res.constraints_native);
  expect_reference_optimum(res, 1e-5, 1e-7);
  EXPECT_LE(res.c[0], 1e-10);
}

TEST(Nlopt, SlsqpWithAnalyticGradientsFindsIt) {
  NloptOptions o = budgeted(nlopt::LD_SLSQP, 2000);
  o.xtol_rel = 1e-12;
  o.ftol_rel = 1e-14;
  const NloptResult res = minimise(rosenbrock_on_disc(), {0.0, 0.0}, o);
  ASSERT_TRUE(res.feasible);
  expect_reference_optimum(res, 1e-7, 1e-10);
}

TEST(Nlopt, IsresThenCobylaFindsIt) {
  const Reference r = reference_optimum();
  NloptOptions g = budgeted(nlopt::GN_ISRES, 3000);
  g.seed = 7;
  const NloptResult global = minimise(rosenbrock_on_disc(), {-1.0, 1.0}, g);
  ASSERT_TRUE(global.feasible);
  EXPECT_EQ(global.code, nlopt::MAXEVAL_REACHED);  // ISRES never meets xtol: budgeted
  EXPECT_EQ(global.evaluations, 3000 + 1);         // the budget, plus the re-check
  NloptOptions l = budgeted(nlopt::LN_COBYLA, 5000);
  l.xtol_rel = 1e-10;
  const NloptResult local = minimise(rosenbrock_on_disc(), global.x, l);
  ASSERT_TRUE(local.feasible);
  EXPECT_NEAR(local.x[0], r.x, 1e-5);
  EXPECT_NEAR(local.f, r.f, 1e-7);
}

// DIRECT-L refuses nonlinear constraints: kAuto penalises, kNative is an error.
TEST(Nlopt, DirectIsPenalisedAndNativeIsRefused) {
  NloptOptions o = budgeted(nlopt::GN_DIRECT_L, 3000);
  const NloptResult res = minimise(rosenbrock_on_disc(), {0.0, 0.0}, o);
  EXPECT_FALSE(res.constraints_native);
  ASSERT_TRUE(res.feasible);
  EXPECT_LT(res.f, 0.06);  // near the optimum 0.0457 on this budget
  o.constraint_mode = ConstraintMode::kNative;
  EXPECT_THROW(minimise(rosenbrock_on_disc(), {0.0, 0.0}, o), NloptError);
}

TEST(Nlopt, SameSeedSameRunOtherSeedOtherRun) {
  NloptOptions o = budgeted(nlopt::GN_ISRES, 500);
  o.seed = 11;
  const NloptResult a = minimise(rosenbrock_on_disc(), {0.0, 0.0}, o);
  const NloptResult b = minimise(rosenbrock_on_disc(), {0.0, 0.0}, o);
  EXPECT_EQ(a.x, b.x);  // bitwise
  EXPECT_EQ(a.f, b.f);
  o.seed = 12;
  const NloptResult c = minimise(rosenbrock_on_disc(), {0.0, 0.0}, o);
  EXPECT_NE(a.x, c.x);
}

// An exception in the problem function (any type) stops NLopt and becomes one NloptError naming
// the algorithm and carrying the message; cause() holds the original.
TEST(Nlopt, ExceptionInCallbackBecomesACleanError) {
  for (const auto algorithm : {nlopt::LN_COBYLA, nlopt::GN_ISRES, nlopt::GN_DIRECT_L,
                               nlopt::LD_SLSQP, nlopt::GN_MLSL_LDS}) {
    NloptProblem p = rosenbrock_on_disc();
    long calls = 0;
    const NloptFunction inner = p.function;
    p.function = [&](const std::vector<double>& x, bool g, NloptEvaluation& out) {
      if (++calls == 25) throw std::domain_error("boom at 25");
      inner(x, g, out);
    };
    NloptOptions o;
    o.algorithm = algorithm;
    o.max_evaluations = 1000;
    o.seed = 1;
    try {
      minimise(p, {0.1, 0.1}, o);
      ADD_FAILURE() << algorithm_id(algorithm) << ": no exception";
    } catch (const NloptError& e) {
      EXPECT_EQ(std::string(e.what()),
                algorithm_id(algorithm) + ": the problem function threw: boom at 25");
      ASSERT_TRUE(e.cause());
      EXPECT_THROW(std::rethrow_exception(e.cause()), std::domain_error);
    }
    EXPECT_EQ(calls, 25) << algorithm_id(algorithm) << ": evaluated after the exception";
  }
  NloptProblem p = rosenbrock_on_disc();
  p.function = [](const std::vector<double>&, bool, NloptEvaluation&) { throw 42; };
  NloptOptions o;
  try {
    minimise(p, {0.0, 0.0}, o);
    ADD_FAILURE() << "no exception";
  } catch (const NloptError& e) {
    EXPECT_EQ(std::string(e.what()), "LN_COBYLA: the problem function threw: unknown exception");
  }
}

// min x^2 subject to x >= 1, penalised with a weak weight w = 0.1: the penalised minimum
// x = w/2 = 0.05 is infeasible, so the point NLopt returns is infeasible; the layer returns the
// best feasible point it evaluated instead (x >= 1, f = x^2 the smallest seen).
TEST(Nlopt, BestFeasiblePointIsKeptWhenTheFinalPointIsInfeasible) {
  std::vector<std::pair<double, double>> seen;  // (x, f) of feasible evaluations
  NloptProblem p;
  p.lower = {-3.0};
  p.upper = {3.0};
  p.constraints = 1;
  p.function = [&](const std::vector<double>& x, bool, NloptEvaluation& out) {
    out.f = x[0] * x[0];
    out.c[0] = 1.0 - x[0];
    if (out.c[0] <= 0) seen.push_back({x[0], out.f});
  };
  NloptOptions o;
  o.algorithm = nlopt::LN_BOBYQA;  // no nonlinear constraints: penalised
  o.penalty_weight = 0.1;
  o.max_evaluations = 200;
  o.xtol_rel = 1e-12;
  const NloptResult res = minimise(p, {2.5}, o);
  EXPECT_FALSE(res.constraints_native);
  EXPECT_FALSE(res.final_feasible);
  EXPECT_NEAR(res.final_x[0], 0.05, 1e-6);
  ASSERT_TRUE(res.feasible);
  ASSERT_FALSE(seen.empty());
  double best = HUGE_VAL;
  for (const auto& s : seen) best = std::min(best, s.second);
  EXPECT_EQ(res.f, best);
  EXPECT_GE(res.x[0], 1.0);
  EXPECT_LE(res.c[0], 0.0);
}

// COBYLA stopped by its budget while it still walks outside the feasible set returns an
// infeasible point; the layer keeps the feasible start.
TEST(Nlopt, CobylaStoppedOutsideTheFeasibleSetKeepsTheFeasibleStart) {
  NloptProblem p;
  p.lower = {-10.0, -10.0};
  p.upper = {10.0, 10.0};
  p.constraints = 1;
  // min -(x + y) on the disc of radius 1 centred at (0, 0): optimum (1, 1)/sqrt(2).
  p.function = [](const std::vector<double>& x, bool, NloptEvaluation& out) {
    out.f = -(x[0] + x[1]);
    out.c[0] = x[0] * x[0] + x[1] * x[1] - 1.0;
  };
  NloptOptions o;
  o.algorithm = nlopt::LN_COBYLA;
  o.initial_step = {3.0, 3.0};  // the first trial steps leave the disc
  o.max_evaluations = 3;
  const NloptResult res = minimise(p, {0.0, 0.0}, o);
  EXPECT_EQ(res.code, nlopt::MAXEVAL_REACHED);
  ASSERT_TRUE(res.feasible);
  EXPECT_LE(res.c[0], 0.0);
  EXPECT_FALSE(res.final_feasible) << "COBYLA's returned point happened to be feasible";
  EXPECT_EQ(res.x, (std::vector<double>{0.0, 0.0}));
}

TEST(Nlopt, NonFiniteValuesAreNeverKept) {
  NloptProblem p;
  p.lower = {-2.0};
  p.upper = {2.0};
  p.function = [](const std::vector<double>& x, bool, NloptEvaluation& out) {
    out.f = x[0] < 0.5 ? std::nan("") : (x[0] - 1.0) * (x[0] - 1.0);
  };
  NloptOptions o = budgeted(nlopt::GN_DIRECT_L, 300);
  const NloptResult res = minimise(p, {1.5}, o);
  ASSERT_TRUE(res.feasible);
  EXPECT_TRUE(std::isfinite(res.f));
  EXPECT_NEAR(res.x[0], 1.0, 1e-2);
}

TEST(Nlopt, BadInputIsAnError) {
  NloptOptions o;
  EXPECT_THROW(minimise(rosenbrock_on_disc(), {2.0, 0.0}, o), NloptError);  // outside bounds
  EXPECT_THROW(minimise(rosenbrock_on_disc(), {0.0}, o), NloptError);       // wrong size
  o.max_evaluations = 0;
  EXPECT_THROW(minimise(rosenbrock_on_disc(), {0.0, 0.0}, o), NloptError);
  NloptProblem p = rosenbrock_on_disc();
  p.function = nullptr;
  EXPECT_THROW(minimise(p, {0.0, 0.0}, NloptOptions{}), NloptError);
}

TEST(Nlopt, TimeBudgetStopsTheRun) {
  NloptProblem p = rosenbrock_on_disc();
  NloptOptions o = budgeted(nlopt::GN_ISRES, 1000000000L);
  o.max_seconds = 0.2;
  o.seed = 3;
  // Stopped by the time budget, not by the (unreachable) evaluation budget, with a feasible
  // point; how long it took is not asserted (machine speed).
  const NloptResult res = minimise(p, {0.0, 0.0}, o);
  EXPECT_EQ(res.code, nlopt::MAXTIME_REACHED);
  EXPECT_LT(res.evaluations, o.max_evaluations);
  EXPECT_TRUE(res.feasible);
}

TEST(Nlopt, Names) {
  EXPECT_EQ(algorithm_id(nlopt::LN_COBYLA), "LN_COBYLA");
  EXPECT_EQ(algorithm_from_id("gn_isres"), nlopt::GN_ISRES);
  EXPECT_FALSE(algorithm_from_id("nope").has_value());
  EXPECT_TRUE(supports_inequality_constraints(nlopt::LN_COBYLA));
  EXPECT_FALSE(supports_inequality_constraints(nlopt::GN_DIRECT_L));
  EXPECT_TRUE(uses_gradients(nlopt::LD_SLSQP));
  EXPECT_FALSE(uses_gradients(nlopt::LN_COBYLA));
  EXPECT_EQ(result_name(nlopt::MAXEVAL_REACHED), "MAXEVAL_REACHED");
}

}  // namespace
}  // namespace slvs::solvers
