// Tests for slvs::solvers::CvodeIntegrator. Expected values are closed-form solutions:
// x' = -x gives x(t) = x0 exp(-(t - t0)); x'' = -x has period 2 pi.
#include <slvs/solvers/cvode.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace slvs::solvers {
namespace {

using Status = CvodeIntegrator::Result::Status;

// gtest only (the suite does not link gmock).
::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << text << "\" does not contain \"" << part << "\"";
}

const OdeRhs kDecay = [](double, const Eigen::VectorXd& x, Eigen::VectorXd& dxdt) {
  dxdt = -x;
  return 0;
};

const OdeRhs kOscillator = [](double, const Eigen::VectorXd& x, Eigen::VectorXd& dxdt) {
  dxdt[0] = x[1];
  dxdt[1] = -x[0];
  return 0;
};

CvodeOptions Tight(CvodeMethod method) {
  CvodeOptions options;
  options.method = method;
  options.rtol = 1e-10;
  options.atol = 1e-12;
  return options;
}

Eigen::VectorXd Scalar(double v) {
  return Eigen::VectorXd::Constant(1, v);
}

// Starts the one-state `integrator` at x(0) = 1 and advances it to `t`: the result, x the state
// reached.
CvodeIntegrator::Result advance_from_one(CvodeIntegrator& integrator, double t,
                                         Eigen::VectorXd& x) {
  integrator.reset(0.0, Scalar(1.0));
  return integrator.advance(t, x);
}

// The same for the one-state `rhs`, default tolerances and at most `max_steps` steps.
CvodeIntegrator::Result advance_from_one(const OdeRhs& rhs, long max_steps, double t,
                                         Eigen::VectorXd& x) {
  CvodeOptions options;
  options.max_steps = max_steps;
  CvodeIntegrator integrator(1, rhs, options);
  return advance_from_one(integrator, t, x);
}

// The oscillator, tight Adams tolerances, at most `max_steps` steps per reset().
CvodeIntegrator oscillator_with_budget(long max_steps) {
  CvodeOptions options = Tight(CvodeMethod::kAdams);
  options.max_steps = max_steps;
  return CvodeIntegrator(2, kOscillator, options);
}

class CvodeMethodTest : public ::testing::TestWithParam<CvodeMethod> {};

INSTANTIATE_TEST_SUITE_P(BothMethods, CvodeMethodTest,
                         ::testing::Values(CvodeMethod::kAdams, CvodeMethod::kBdf),
                         [](const ::testing::TestParamInfo<CvodeMethod>& param_info) {
                           return param_info.param == CvodeMethod::kAdams ? "Adams" : "Bdf";
                         });

TEST_P(CvodeMethodTest, ExponentialDecayMatchesClosedForm) {
  CvodeIntegrator integrator(1, kDecay, Tight(GetParam()));
  Eigen::VectorXd x;
  const auto result = advance_from_one(integrator, 2.0, x);
  ASSERT_EQ(result.status, Status::kReachedTime) << result.message;
  EXPECT_EQ(result.t, 2.0);
  EXPECT_EQ(integrator.current_time(), 2.0);
  ASSERT_EQ(x.size(), 1);
  const double expected = std::exp(-2.0);
  EXPECT_NEAR(x[0], expected, 1e-8 * expected);  // 1e-8 relative
  EXPECT_GT(integrator.steps(), 0);
  EXPECT_GE(integrator.rhs_evaluations(), integrator.steps());
  EXPECT_GT(integrator.last_step(), 0.0);
}

TEST_P(CvodeMethodTest, HarmonicOscillatorReturnsAfterOnePeriod) {
  CvodeIntegrator integrator(2, kOscillator, Tight(GetParam()));
  const Eigen::Vector2d x0(1.0, 0.0);
  integrator.reset(0.0, x0);
  Eigen::VectorXd x;
  const auto result = integrator.advance(2.0 * std::numbers::pi, x);
  ASSERT_EQ(result.status, Status::kReachedTime) << result.message;
  EXPECT_LT((x - x0).norm(), 1e-7);
}

TEST(CvodeIntegrator, RootFiresAtLn2AndIntegrationContinues) {
  CvodeIntegrator integrator(1, kDecay, Tight(CvodeMethod::kAdams));
  integrator.set_roots(1, [](double, const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    g[0] = x[0] - 0.5;
    return 0;
  });
  Eigen::VectorXd x;
  auto result = advance_from_one(integrator, 2.0, x);
  ASSERT_EQ(result.status, Status::kRoot) << result.message;
  EXPECT_EQ(result.roots, std::vector<int>{0});
  EXPECT_EQ(result.flag, 2);  // CV_ROOT_RETURN
  EXPECT_NEAR(result.t, std::log(2.0), 1e-8);
  EXPECT_NEAR(x[0], 0.5, 1e-8);
  EXPECT_EQ(integrator.current_time(), result.t);

  result = integrator.advance(2.0, x);
  ASSERT_EQ(result.status, Status::kReachedTime) << result.message;
  EXPECT_EQ(result.t, 2.0);
  EXPECT_TRUE(result.roots.empty());
  EXPECT_NEAR(x[0], std::exp(-2.0), 1e-8 * std::exp(-2.0));
}

TEST(CvodeIntegrator, SeveralRootsFireInOrder) {
  CvodeIntegrator integrator(1, kDecay, Tight(CvodeMethod::kBdf));
  integrator.set_roots(2, [](double, const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    g[0] = x[0] - 0.5;
    g[1] = x[0] - 0.25;
    return 0;
  });
  Eigen::VectorXd x;
  auto result = advance_from_one(integrator, 3.0, x);
  ASSERT_EQ(result.status, Status::kRoot);
  EXPECT_EQ(result.roots, std::vector<int>{0});
  EXPECT_NEAR(result.t, std::log(2.0), 1e-8);
  result = integrator.advance(3.0, x);
  ASSERT_EQ(result.status, Status::kRoot);
  EXPECT_EQ(result.roots, std::vector<int>{1});
  EXPECT_NEAR(result.t, std::log(4.0), 1e-8);
  result = integrator.advance(3.0, x);
  EXPECT_EQ(result.status, Status::kReachedTime);
}

TEST(CvodeIntegrator, RootDirectionFilters) {
  const OdeRoots half = [](double, const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    g[0] = x[0] - 0.5;
    return 0;
  };
  Eigen::VectorXd x;
  {
    // x - 0.5 falls through zero: a rising-only root must not fire.
    CvodeIntegrator integrator(1, kDecay, Tight(CvodeMethod::kAdams));
    integrator.set_roots(1, half, {+1});
    integrator.reset(0.0, Scalar(1.0));
    const auto result = integrator.advance(2.0, x);
    EXPECT_EQ(result.status, Status::kReachedTime);
    EXPECT_EQ(result.t, 2.0);
  }
  {
    // Control: falling-only fires.
    CvodeIntegrator integrator(1, kDecay, Tight(CvodeMethod::kAdams));
    integrator.set_roots(1, half, {-1});
    integrator.reset(0.0, Scalar(1.0));
    const auto result = integrator.advance(2.0, x);
    EXPECT_EQ(result.status, Status::kRoot);
    EXPECT_NEAR(result.t, std::log(2.0), 1e-8);
  }
}

TEST(CvodeIntegrator, SetRootsAfterResetTakesEffectFromCurrentTime) {
  CvodeIntegrator integrator(1, kDecay, Tight(CvodeMethod::kAdams));
  integrator.reset(0.0, Scalar(1.0));
  Eigen::VectorXd x;
  ASSERT_EQ(integrator.advance(0.5, x).status, Status::kReachedTime);
  const long steps_before = integrator.steps();
  integrator.set_roots(1, [](double, const Eigen::VectorXd& state, Eigen::VectorXd& g) {
    g[0] = state[0] - 0.25;
    return 0;
  });
  EXPECT_EQ(integrator.steps(), steps_before);  // counters survive the internal restart
  const auto result = integrator.advance(3.0, x);
  ASSERT_EQ(result.status, Status::kRoot) << result.message;
  EXPECT_NEAR(result.t, std::log(4.0), 1e-8);
  EXPECT_GT(integrator.steps(), steps_before);
}

TEST(CvodeIntegrator, ThrowingRhsReportsFailureWithMessage) {
  const OdeRhs rhs = [](double t, const Eigen::VectorXd& x, Eigen::VectorXd& dxdt) {
    if (t > 0.5) throw std::runtime_error("rhs exploded");
    dxdt = -x;
    return 0;
  };
  CvodeIntegrator integrator(1, rhs, Tight(CvodeMethod::kBdf));
  integrator.reset(0.0, Scalar(1.0));
  Eigen::VectorXd x;
  ::testing::internal::CaptureStderr();
  const auto result = integrator.advance(2.0, x);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(result.status, Status::kFailure);
  EXPECT_EQ(result.message, "rhs exploded");
  EXPECT_LT(result.flag, 0);
  EXPECT_LE(result.t, 0.5 + 1e-12);
  EXPECT_GT(result.t, 0.0);
  // The state reported is the last successful one: still on the exact solution.
  EXPECT_NEAR(x[0], std::exp(-result.t), 1e-8);
  EXPECT_TRUE(err.empty()) << err;  // CVODE printed nothing
}

TEST(CvodeIntegrator, ThrowingRootFunctionReportsFailure) {
  CvodeIntegrator integrator(1, kDecay, Tight(CvodeMethod::kAdams));
  integrator.set_roots(1, [](double t, const Eigen::VectorXd&, Eigen::VectorXd& g) -> int {
    if (t > 0.3) throw std::logic_error("root boom");
    g[0] = 1.0;
    return 0;
  });
  Eigen::VectorXd x;
  const auto result = advance_from_one(integrator, 2.0, x);
  EXPECT_EQ(result.status, Status::kFailure);
  EXPECT_EQ(result.message, "root boom");
}

// A callback that resizes its output fails the run, and the message says what and to which size.
TEST(CvodeIntegrator, ResizingCallbacksFailWithTheSizes) {
  const OdeRhs rhs = [](double, const Eigen::VectorXd&, Eigen::VectorXd& dxdt) {
    dxdt = Eigen::VectorXd::Zero(3);
    return 0;
  };
  Eigen::VectorXd x;
  const auto result = advance_from_one(rhs, 50, 1.0, x);
  EXPECT_EQ(result.status, Status::kFailure);
  EXPECT_EQ(result.message, "right-hand side resized dxdt to 3 (dimension 1)");

  CvodeIntegrator integrator(1, kDecay);
  integrator.set_roots(1, [](double, const Eigen::VectorXd&, Eigen::VectorXd& g) {
    g = Eigen::VectorXd::Ones(2);
    return 0;
  });
  const auto roots = advance_from_one(integrator, 1.0, x);
  EXPECT_EQ(roots.status, Status::kFailure);
  EXPECT_EQ(roots.message, "root function resized g to 2 (1 roots)");
}

TEST(CvodeIntegrator, NanRhsFailsWithoutHanging) {
  const OdeRhs rhs = [](double, const Eigen::VectorXd&, Eigen::VectorXd& dxdt) {
    dxdt.setConstant(std::numeric_limits<double>::quiet_NaN());
    return 0;
  };
  Eigen::VectorXd x;
  const auto result = advance_from_one(rhs, 50, 1.0, x);
  EXPECT_EQ(result.status, Status::kFailure);
  EXPECT_FALSE(result.message.empty());
  EXPECT_EQ(result.t, 0.0);
  EXPECT_EQ(x[0], 1.0);
}

TEST(CvodeIntegrator, RhsTurningNanMidwayFailsNearThatTime) {
  const OdeRhs rhs = [](double t, const Eigen::VectorXd& x, Eigen::VectorXd& dxdt) {
    dxdt = -x;
    if (t > 1.0) dxdt[0] = std::numeric_limits<double>::quiet_NaN();
    return 0;
  };
  Eigen::VectorXd x;
  const auto result = advance_from_one(rhs, 500, 2.0, x);
  EXPECT_EQ(result.status, Status::kFailure);
  EXPECT_LE(result.t, 1.0 + 1e-9);
  EXPECT_TRUE(Contains(result.message, "non-finite"));
}

TEST(CvodeIntegrator, NanRootFunctionFails) {
  CvodeIntegrator integrator(1, kDecay);
  integrator.set_roots(1, [](double, const Eigen::VectorXd&, Eigen::VectorXd& g) {
    g[0] = std::numeric_limits<double>::quiet_NaN();
    return 0;
  });
  Eigen::VectorXd x;
  const auto result = advance_from_one(integrator, 1.0, x);
  EXPECT_EQ(result.status, Status::kFailure);
  EXPECT_TRUE(Contains(result.message, "non-finite"));
}

TEST(CvodeIntegrator, MaxStepsBudgetInOneCall) {
  CvodeIntegrator integrator = oscillator_with_budget(20);
  integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
  Eigen::VectorXd x;
  const auto result = integrator.advance(100.0, x);
  EXPECT_EQ(result.status, Status::kFailure);
  EXPECT_TRUE(Contains(result.message, "max_steps"));
  EXPECT_EQ(integrator.steps(), 20);
  EXPECT_GT(result.t, 0.0);
  EXPECT_LT(result.t, 100.0);
  // The reported state is on the exact solution (cos t, -sin t).
  EXPECT_NEAR(x[0], std::cos(result.t), 1e-7);
  EXPECT_NEAR(x[1], -std::sin(result.t), 1e-7);
}

TEST(CvodeIntegrator, MaxStepsBudgetIsCumulativeAcrossCalls) {
  CvodeIntegrator integrator = oscillator_with_budget(200);
  integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
  Eigen::VectorXd x;
  CvodeIntegrator::Result result{};
  int calls = 0;
  for (double t = 0.5; t < 1000.0; t += 0.5) {
    result = integrator.advance(t, x);
    ++calls;
    if (result.status != Status::kReachedTime) break;
  }
  EXPECT_GT(calls, 1);  // no single call exhausts it
  EXPECT_EQ(result.status, Status::kFailure);
  EXPECT_TRUE(Contains(result.message, "max_steps"));
  EXPECT_LE(integrator.steps(), 200);
  // Exhausted: the next call fails at once; reset() restores the budget.
  EXPECT_EQ(integrator.advance(2000.0, x).status, Status::kFailure);
  integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
  EXPECT_EQ(integrator.steps(), 0);
  EXPECT_EQ(integrator.advance(1.0, x).status, Status::kReachedTime);
}

TEST_P(CvodeMethodTest, ResetReusesTheIntegrator) {
  CvodeIntegrator integrator(1, kDecay, Tight(GetParam()));
  integrator.set_roots(1, [](double, const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    g[0] = x[0] - 0.5;
    return 0;
  });
  Eigen::VectorXd x;
  integrator.reset(0.0, Scalar(1.0));
  auto result = integrator.advance(1.0, x);
  ASSERT_EQ(result.status, Status::kRoot);
  ASSERT_EQ(integrator.advance(1.0, x).status, Status::kReachedTime);

  // New initial state and time: x(6) = 2 exp(-1); the root x = 0.5 is at 5 + ln 4.
  integrator.reset(5.0, Scalar(2.0));
  EXPECT_EQ(integrator.current_time(), 5.0);
  result = integrator.advance(6.0, x);
  ASSERT_EQ(result.status, Status::kReachedTime) << result.message;
  EXPECT_NEAR(x[0], 2.0 * std::exp(-1.0), 1e-8 * 2.0 * std::exp(-1.0));
  result = integrator.advance(10.0, x);
  ASSERT_EQ(result.status, Status::kRoot);
  EXPECT_NEAR(result.t, 5.0 + std::log(4.0), 1e-8);
}

TEST(CvodeIntegrator, ResetAfterFailureRecovers) {
  bool explode = true;
  const OdeRhs rhs = [&explode](double t, const Eigen::VectorXd& x, Eigen::VectorXd& dxdt) {
    if (explode && t > 0.2) throw std::runtime_error("first run fails");
    dxdt = -x;
    return 0;
  };
  CvodeIntegrator integrator(1, rhs, Tight(CvodeMethod::kBdf));
  integrator.reset(0.0, Scalar(1.0));
  Eigen::VectorXd x;
  ASSERT_EQ(integrator.advance(1.0, x).status, Status::kFailure);
  explode = false;
  integrator.reset(0.0, Scalar(1.0));
  const auto result = integrator.advance(1.0, x);
  ASSERT_EQ(result.status, Status::kReachedTime) << result.message;
  EXPECT_TRUE(result.message.empty());
  EXPECT_NEAR(x[0], std::exp(-1.0), 1e-8);
}

TEST(CvodeIntegrator, AdvanceToCurrentTimeReturnsCurrentState) {
  CvodeIntegrator integrator(1, kDecay);
  integrator.reset(1.0, Scalar(3.0));
  Eigen::VectorXd x;
  const auto result = integrator.advance(1.0, x);
  EXPECT_EQ(result.status, Status::kReachedTime);
  EXPECT_EQ(result.t, 1.0);
  EXPECT_EQ(x[0], 3.0);
}

TEST(CvodeIntegrator, MovedIntegratorKeepsWorking) {
  CvodeIntegrator first(1, kDecay, Tight(CvodeMethod::kAdams));
  first.reset(0.0, Scalar(1.0));
  Eigen::VectorXd x;
  ASSERT_EQ(first.advance(1.0, x).status, Status::kReachedTime);
  CvodeIntegrator second(std::move(first));
  const auto result = second.advance(2.0, x);
  ASSERT_EQ(result.status, Status::kReachedTime) << result.message;
  EXPECT_NEAR(x[0], std::exp(-2.0), 1e-8 * std::exp(-2.0));
  EXPECT_THROW(first.advance(3.0, x), std::logic_error);  // NOLINT(bugprone-use-after-move)
}

TEST(CvodeIntegrator, InvalidArgumentsThrow) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const auto throws_naming = [](auto&& make, const std::string& name) {
    try {
      make();
      ADD_FAILURE() << "no exception for " << name;
    } catch (const std::invalid_argument& e) {
      EXPECT_TRUE(Contains(e.what(), name));
    }
  };
  const auto with = [](auto edit) {
    CvodeOptions options;
    edit(options);
    return options;
  };
  throws_naming([] { CvodeIntegrator(0, kDecay); }, "dimension");
  throws_naming([] { CvodeIntegrator(-3, kDecay); }, "dimension");
  throws_naming([] { CvodeIntegrator(1, OdeRhs{}); }, "rhs");
  for (double bad : {0.0, -1e-6, nan, inf}) {
    throws_naming([&] { CvodeIntegrator(1, kDecay, with([&](auto& o) { o.rtol = bad; })); },
                  "rtol");
    throws_naming([&] { CvodeIntegrator(1, kDecay, with([&](auto& o) { o.atol = bad; })); },
                  "atol");
  }
  throws_naming([&] { CvodeIntegrator(1, kDecay, with([](auto& o) { o.max_steps = 0; })); },
                "max_steps");
  throws_naming([&] { CvodeIntegrator(1, kDecay, with([](auto& o) { o.max_step = -1.0; })); },
                "max_step");
  throws_naming([&] { CvodeIntegrator(1, kDecay, with([&](auto& o) { o.initial_step = nan; })); },
                "initial_step");

  CvodeIntegrator integrator(1, kDecay);
  Eigen::VectorXd x;
  EXPECT_THROW(integrator.advance(1.0, x), std::logic_error);  // before reset()
  throws_naming([&] { integrator.reset(0.0, Eigen::VectorXd::Ones(2)); }, "x0");
  throws_naming([&] { integrator.reset(nan, Scalar(1.0)); }, "t0");
  throws_naming([&] { integrator.reset(0.0, Scalar(inf)); }, "x0");
  const OdeRoots g = [](double, const Eigen::VectorXd&, Eigen::VectorXd& out) {
    out.setZero();
    return 0;
  };
  throws_naming([&] { integrator.set_roots(-1, g); }, "count");
  throws_naming([&] { integrator.set_roots(1, OdeRoots{}); }, "roots");
  throws_naming([&] { integrator.set_roots(2, g, {1}); }, "directions");
  throws_naming([&] { integrator.set_roots(1, g, {2}); }, "directions");
  integrator.reset(0.0, Scalar(1.0));
  throws_naming([&] { integrator.advance(nan, x); }, "t_out");
}

}  // namespace
}  // namespace slvs::solvers
