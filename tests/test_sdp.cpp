// The CSDP layer (solvers/sdp.hpp): known optima (largest eigenvalue, Lyapunov inequality),
// infeasible and unbounded problems reported in CSDP's convention, input validation naming the
// block, silence on stdout and indifference to a param.csdp file in the working directory.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Eigenvalues>

#include <slvs/solvers/sdp.hpp>
#include <slvs/verify/lyapunov.hpp>

namespace slvs::solvers {
namespace {

// A fixed symmetric 4x4 matrix with distinct eigenvalues.
Eigen::MatrixXd test_matrix() {
  Eigen::MatrixXd A(4, 4);
  A << 2.0, -1.0, 0.5, 0.3,  //
      -1.0, 3.0, 0.7, -0.2,  //
      0.5, 0.7, 1.0, 0.4,    //
      0.3, -0.2, 0.4, -0.5;
  return A;
}

// min t  s.t.  t I - A >= 0: the largest eigenvalue of A.
LmiProblem largest_eigenvalue_problem(const Eigen::MatrixXd& A) {
  const Eigen::Index n = A.rows();
  LmiProblem p;
  p.c = Eigen::VectorXd::Ones(1);
  p.blocks.push_back({-A, {Eigen::MatrixXd::Identity(n, n)}});
  return p;
}

// One scalar inequality f0 + f1 y >= 0 as a 1x1 block.
LmiBlock scalar(double f0, double f1) {
  return {Eigen::MatrixXd::Constant(1, 1, f0), {Eigen::MatrixXd::Constant(1, 1, f1)}};
}

TEST(Sdp, LargestEigenvalue) {
  const Eigen::MatrixXd A = test_matrix();
  const double lambda_max =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A).eigenvalues().maxCoeff();
  const SdpResult r = solve_lmi(largest_eigenvalue_problem(A));
  ASSERT_EQ(r.status, SdpStatus::kSolved) << r.detail;
  EXPECT_EQ(r.csdp_code, 0);
  ASSERT_EQ(r.y.size(), 1);
  EXPECT_NEAR(r.y(0), lambda_max, 1e-6);
  EXPECT_NEAR(r.objective, lambda_max, 1e-6);
  EXPECT_NEAR(r.bound, lambda_max, 1e-6);  // -tr(F0 X) = tr(A X) at the optimal X
  EXPECT_GT(r.min_eigenvalue, -1e-7);
  EXPECT_LT(r.min_eigenvalue, 1e-6);  // t I - A is singular at the optimum
}

// The variables of a symmetric n x n matrix P (upper triangle, row by row) and their basis
// matrices E: P = sum_v y_v E_v.
std::vector<Eigen::MatrixXd> symmetric_basis(int n) {
  std::vector<Eigen::MatrixXd> basis;
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, n);
      E(i, j) = E(j, i) = 1.0;
      basis.push_back(E);
    }
  return basis;
}

// Find P >= I with A'P + PA <= -I minimising trace P. With X the solution of A'X + XA = -I,
// every feasible P has P >= X (A'(P - X) + (P - X)A <= 0, A Hurwitz), so when X >= I the optimum
// is P = X.
TEST(Sdp, LyapunovInequalityMinimisesTheTrace) {
  Eigen::MatrixXd A(3, 3);
  A << -0.3, 1.0, 0.0,  //
      -1.0, -0.3, 0.5,  //
      0.0, 0.0, -0.4;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(3, 3);
  const Eigen::MatrixXd X = verify::solve_lyapunov(A, I);
  ASSERT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(X).eigenvalues().minCoeff(), 1.0);

  const std::vector<Eigen::MatrixXd> E = symmetric_basis(3);
  LmiProblem p;
  p.c = Eigen::VectorXd::Zero(Eigen::Index(E.size()));
  LmiBlock above_identity{-I, {}}, decreasing{-I, {}};
  for (std::size_t v = 0; v < E.size(); ++v) {
    p.c(Eigen::Index(v)) = E[v].trace();
    above_identity.F.push_back(E[v]);
    decreasing.F.push_back(-(A.transpose() * E[v] + E[v] * A));
  }
  p.blocks = {above_identity, decreasing};
  const SdpResult r = solve_lmi(p);
  ASSERT_EQ(r.status, SdpStatus::kSolved) << r.detail;

  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(3, 3);
  for (std::size_t v = 0; v < E.size(); ++v) P += r.y(Eigen::Index(v)) * E[v];
  using Solver = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>;
  EXPECT_GT(Solver(P - I).eigenvalues().minCoeff(), -1e-7);
  EXPECT_LT(Solver(A.transpose() * P + P * A + I).eigenvalues().maxCoeff(), 1e-7);
  EXPECT_NEAR(P.trace(), X.trace(), 1e-6 * X.trace());
  EXPECT_NEAR((P - X).norm(), 0.0, 1e-5 * X.norm());
}

// y >= 1 and y <= 0: the LMI, CSDP's dual (D), is infeasible: kDualInfeasible.
TEST(Sdp, InfeasibleLmiIsDualInfeasible) {
  LmiProblem p;
  p.c = Eigen::VectorXd::Ones(1);
  p.blocks = {scalar(-1.0, 1.0), scalar(0.0, -1.0)};
  const SdpResult r = solve_lmi(p);
  EXPECT_EQ(r.status, SdpStatus::kDualInfeasible) << r.detail;
  EXPECT_EQ(r.csdp_code, 2);
  EXPECT_NE(r.detail.find("infeasible"), std::string::npos) << r.detail;
}

// min -y1 s.t. y1 + 1 >= 0 and [[1 + y1, y2], [y2, 1]] >= 0: y1 grows without bound, so CSDP's
// primal (P) is infeasible: kPrimalInfeasible, y a ray with c'y = -1 and sum y_i F_i >= 0.
TEST(Sdp, UnboundedLmiIsPrimalInfeasible) {
  LmiProblem p;
  p.c = Eigen::Vector2d(-1.0, 0.0);
  LmiBlock line{Eigen::MatrixXd::Ones(1, 1),
                {Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1)}};
  Eigen::MatrixXd F1 = Eigen::MatrixXd::Zero(2, 2), F2 = Eigen::MatrixXd::Zero(2, 2);
  F1(0, 0) = 1.0;
  F2(0, 1) = F2(1, 0) = 1.0;
  LmiBlock matrix{Eigen::MatrixXd::Identity(2, 2), {F1, F2}};
  p.blocks = {line, matrix};
  const SdpResult r = solve_lmi(p);
  EXPECT_EQ(r.status, SdpStatus::kPrimalInfeasible) << r.detail;
  EXPECT_EQ(r.csdp_code, 1);
  EXPECT_NEAR(r.objective, -1.0, 1e-6);  // the certificate's normalisation
  EXPECT_GT(r.y(0), 0.0);                // the ray increases y1
}

// Expects solve_lmi to throw std::invalid_argument whose message contains every `words`.
void expect_refused(const LmiProblem& p, std::initializer_list<const char*> words) {
  try {
    solve_lmi(p);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    for (const char* w : words)
      EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << e.what();
  }
}

TEST(Sdp, BadInputThrowsNamingTheBlock) {
  const LmiProblem good = largest_eigenvalue_problem(test_matrix());
  LmiProblem two = good;
  two.blocks.push_back(scalar(1.0, 1.0));

  LmiProblem p = two;
  p.blocks[1].F[0](0, 0) = std::nan("");
  expect_refused(p, {"block 1", "F[0]", "non-finite"});

  p = two;
  p.blocks[0].F[0](0, 1) = 2.0;
  expect_refused(p, {"block 0", "F[0]", "not symmetric"});

  p = two;
  p.blocks[0].F0 = Eigen::MatrixXd::Zero(3, 3);
  expect_refused(p, {"block 0", "F[0]", "4x4", "expected 3x3"});

  p = two;
  p.blocks[1].F.push_back(Eigen::MatrixXd::Ones(1, 1));
  expect_refused(p, {"block 1", "2 matrices", "one per variable (1)"});

  p = two;
  p.c = Eigen::Vector2d(1.0, 0.0);
  for (auto& b : p.blocks) b.F.push_back(Eigen::MatrixXd::Zero(b.F0.rows(), b.F0.rows()));
  expect_refused(p, {"variable 1", "no block"});

  p = two;
  p.c(0) = std::numeric_limits<double>::infinity();
  expect_refused(p, {"c has non-finite"});

  p = two;
  p.c.resize(0);
  expect_refused(p, {"no variables"});

  p = two;
  p.blocks.clear();
  expect_refused(p, {"no blocks"});

  SdpOptions bad;
  bad.tolerance = 0.0;
  EXPECT_THROW(solve_lmi(good, bad), std::invalid_argument);
}

// The iteration limit reaches CSDP: one iteration cannot solve it (code 4, kFailed).
TEST(Sdp, IterationLimitIsAFailure) {
  SdpOptions o;
  o.max_iterations = 1;
  const SdpResult r = solve_lmi(largest_eigenvalue_problem(test_matrix()), o);
  EXPECT_EQ(r.status, SdpStatus::kFailed) << r.detail;
  EXPECT_EQ(r.csdp_code, 4);
  EXPECT_NE(r.detail.find("maximum iterations"), std::string::npos) << r.detail;
}

// Solves from several threads at once (serialised inside: CSDP's op_o keeps its work array in a
// static, and without the mutex this test crashes) give the single-thread answer. The problem
// has many variables, so that op_o runs long: min tr(W P) s.t. P >= B, P symmetric 15 x 15.
TEST(Sdp, ConcurrentCallsAgree) {
  const int n = 15;
  Eigen::MatrixXd B(n, n), W = Eigen::MatrixXd::Identity(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      B(i, j) = std::sin(1.0 + 7 * i + 13 * j) + std::sin(1.0 + 7 * j + 13 * i);
  W(0, 1) = W(1, 0) = 0.3;
  const std::vector<Eigen::MatrixXd> E = symmetric_basis(n);
  LmiProblem p;
  p.c.resize(Eigen::Index(E.size()));
  p.blocks = {{-B, E}};
  for (std::size_t v = 0; v < E.size(); ++v) p.c(Eigen::Index(v)) = (W * E[v]).trace();
  const SdpResult reference = solve_lmi(p);
  ASSERT_EQ(reference.status, SdpStatus::kSolved) << reference.detail;
  std::vector<SdpResult> answers(4 * 5);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 5; ++i) answers[std::size_t(t * 5 + i)] = solve_lmi(p);
    });
  for (std::thread& t : threads) t.join();
  for (const SdpResult& a : answers) EXPECT_EQ(a.y, reference.y);
}

// Diagonal blocks (merged into CSDP's LP block) and dense blocks in one problem: the largest
// eigenvalue again, with bounds t >= 0.5 and t >= lambda_max - 1 that are inactive.
TEST(Sdp, DiagonalAndDenseBlocksTogether) {
  const Eigen::MatrixXd A = test_matrix();
  const double lambda_max =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A).eigenvalues().maxCoeff();
  LmiProblem p = largest_eigenvalue_problem(A);
  p.blocks.insert(p.blocks.begin(), scalar(-0.5, 1.0));
  LmiBlock diagonal{Eigen::Vector2d(-(lambda_max - 1.0), 10.0).asDiagonal(),
                    {Eigen::Vector2d(1.0, 0.5).asDiagonal()}};
  p.blocks.push_back(diagonal);
  const SdpResult r = solve_lmi(p);
  ASSERT_EQ(r.status, SdpStatus::kSolved) << r.detail;
  EXPECT_NEAR(r.y(0), lambda_max, 1e-6);
  // With t >= lambda_max + 0.25 active:
  p.blocks.push_back(scalar(-(lambda_max + 0.25), 1.0));
  const SdpResult s = solve_lmi(p);
  ASSERT_EQ(s.status, SdpStatus::kSolved) << s.detail;
  EXPECT_NEAR(s.y(0), lambda_max + 0.25, 1e-6);
}

TEST(Sdp, PrintsNothingAndIgnoresParamCsdp) {
  const LmiProblem p = largest_eigenvalue_problem(test_matrix());
  const SdpResult reference = solve_lmi(p);
  ASSERT_EQ(reference.status, SdpStatus::kSolved);

  // The capture works: what is printed is seen.
  testing::internal::CaptureStdout();
  std::printf("seen\n");
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "seen\n");

  // A param.csdp that would stop CSDP after one iteration, loosen every tolerance and print at
  // the highest level, were it read.
  namespace fs = std::filesystem;
  const fs::path previous = fs::current_path();
  const fs::path dir = fs::temp_directory_path() / ("slvs_test_sdp_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "param.csdp";
  {
    std::ofstream out(file);
    out << "axtol=1.0e2\natytol=1.0e2\nobjtol=1.0e2\nmaxiter=1\nprintlevel=10\n";
  }
  fs::current_path(dir);
  testing::internal::CaptureStdout();
  SdpResult r;
  std::string printed;
  try {
    r = solve_lmi(p);
    printed = testing::internal::GetCapturedStdout();
  } catch (...) {
    printed = testing::internal::GetCapturedStdout();
    fs::current_path(previous);
    throw;
  }
  fs::current_path(previous);
  fs::remove(file);
  fs::remove(dir);

  EXPECT_EQ(printed, "");
  EXPECT_EQ(r.status, reference.status);
  EXPECT_EQ(r.y(0), reference.y(0));  // the same computation, bit for bit
}

}  // namespace
}  // namespace slvs::solvers
