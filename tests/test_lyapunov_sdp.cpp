// Lyapunov functions by semidefinite programming (verify/lyapunov_sdp.hpp): the common decay rate
// on families where it is known in closed form, families without a common Lyapunov function,
// and the largest level set inside a box, a polytope and around excluded points, with the decay
// LMIs, the monotone log det and the refusals of bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <slvs/verify/lyapunov.hpp>
#include <slvs/verify/lyapunov_sdp.hpp>

namespace slvs::verify {
namespace {

using Family = std::vector<Eigen::MatrixXd>;

double max_eigenvalue(const Eigen::MatrixXd& S) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S).eigenvalues().maxCoeff();
}

// -a I + w J in the plane (J the rotation by 90 degrees): a normal matrix, eigenvalues -a +- iw.
Eigen::MatrixXd damped_rotation(double a, double w) {
  Eigen::MatrixXd A(2, 2);
  A << -a, -w, w, -a;
  return A;
}

// The two Hurwitz matrices [[-1, 10], [0, -1]] and its transpose: their average
// [[-1, 5], [5, -1]] has the eigenvalue 4, so no P serves both.
Family no_common_lyapunov_function() {
  Eigen::MatrixXd A1(2, 2), A2(2, 2);
  A1 << -1, 10, 0, -1;
  A2 << -1, 0, 10, -1;
  return {A1, A2};
}

// The certified rate of P agrees with mu, and P has det 1.
void expect_certified(const MaxDecayResult& r, const Family& As) {
  ASSERT_TRUE(r.feasible) << r.detail;
  ASSERT_EQ(r.P.rows(), As[0].rows());
  EXPECT_NEAR(r.P.determinant(), 1.0, 1e-9);
  EXPECT_NEAR(decay_rate(r.P, As), -2.0 * r.mu, 1e-5);
  EXPECT_LE(r.mu, r.mu_upper * (1 + 1e-12));  // equal when the slowest mode decides
}

TEST(MaxCommonDecay, DiagonalMatrixDecaysAtItsSlowestMode) {
  const Family As{Eigen::Vector3d(-1, -2, -3).asDiagonal()};
  const MaxDecayResult r = max_common_decay(As);
  expect_certified(r, As);
  EXPECT_NEAR(r.mu, 1.0, 1e-6);
  EXPECT_NEAR(r.mu_upper, 1.0, 1e-12);
  EXPECT_LE(r.sdps, 60);
}

// A single diagonalisable A = T diag(-1, -3, -0.5) T^-1 (T far from orthogonal, states of very
// different scales): the rate is the slowest mode's, 0.5, reached by P = T^-T T^-1.
TEST(MaxCommonDecay, NonNormalMatrixWithBadScaling) {
  Eigen::Matrix3d T;
  T << 1, 200, 0, 0, 1, 0.003, 0.5, 0, 0.001;
  const Family As{T * Eigen::Vector3d(-1, -3, -0.5).asDiagonal() * T.inverse()};
  ASSERT_GT(max_eigenvalue(As[0] + As[0].transpose()), 0.0);  // P = I does not work
  const MaxDecayResult r = max_common_decay(As);
  expect_certified(r, As);
  EXPECT_NEAR(r.mu, 0.5, 1e-6);
}

// Damped rotations share P = I; the common rate is the smaller damping.
TEST(MaxCommonDecay, DampedRotationsShareTheIdentity) {
  const Family As{damped_rotation(0.5, 3.0), damped_rotation(2.0, -1.0), damped_rotation(0.8, 0.0)};
  const MaxDecayResult r = max_common_decay(As);
  expect_certified(r, As);
  EXPECT_NEAR(r.mu, 0.5, 1e-6);
  EXPECT_NEAR((r.P - Eigen::MatrixXd::Identity(2, 2)).norm(), 0.0, 1e-3);
}

// Symmetric matrices share P = I too: the rate is the smallest -lambda_max over the family.
TEST(MaxCommonDecay, SymmetricFamilyInThreeDimensions) {
  const double c = std::cos(0.7), s = std::sin(0.7);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  const Family As{Eigen::Vector3d(-1.5, -2, -3).asDiagonal(),
                  R * Eigen::Vector3d(-1.2, -2, -4).asDiagonal() * R.transpose()};
  const MaxDecayResult r = max_common_decay(As);
  expect_certified(r, As);
  EXPECT_NEAR(r.mu, 1.2, 1e-6);
}

// A1 = [[-1, 2], [0, -1.5]] and A2 = S A1 S (S swaps the coordinates): each alone decays at 1,
// the pair more slowly. The family is S-invariant, so some best P is too: P = [[1, q], [q, 1]].
// Then A1'P + PA1 + 2 mu P <= 0 needs (2 - 2mu)(3 - 4q - 2mu) >= (2 - 2.5q + 2mu q)^2, which at
// mu = 1/4 reads (2q - 1/2)^2 <= 0: the common rate is 1/4, with q = 1/4.
TEST(MaxCommonDecay, SwappedPairIsSlowerThanEachMember) {
  Eigen::MatrixXd A1(2, 2), A2(2, 2);
  A1 << -1, 2, 0, -1.5;
  A2 << -1.5, 0, 2, -1;
  const Family As{A1, A2};
  const MaxDecayResult r = max_common_decay(As);
  expect_certified(r, As);
  for (const Eigen::MatrixXd& A : As) EXPECT_NEAR(max_common_decay({A}).mu, 1.0, 1e-6);
  EXPECT_NEAR(r.mu, 0.25, 1e-6);
  EXPECT_NEAR(r.P(0, 1) / r.P(0, 0), 0.25, 1e-3);
  EXPECT_NEAR(r.P(1, 1) / r.P(0, 0), 1.0, 1e-3);
  EXPECT_LT(r.mu_upper - r.mu, 1e-5);  // the bracket closed on it
}

TEST(MaxCommonDecay, NoCommonLyapunovFunctionIsReported) {
  const MaxDecayResult r = max_common_decay(no_common_lyapunov_function());
  EXPECT_FALSE(r.feasible) << r.detail;
  EXPECT_EQ(r.P.size(), 0);
  EXPECT_EQ(r.sdps, 1);
  EXPECT_NE(r.detail.find("no common quadratic Lyapunov function"), std::string::npos) << r.detail;
}

TEST(MaxCommonDecay, UnstableMemberIsReportedWithoutSolving) {
  const Family As{damped_rotation(1.0, 1.0), damped_rotation(-0.1, 2.0)};
  const MaxDecayResult r = max_common_decay(As);
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.sdps, 0);
  EXPECT_NE(r.detail.find("linearisations[1] is not Hurwitz"), std::string::npos) << r.detail;
}

// Expects `call` to throw std::invalid_argument whose message contains `field`.
template <typename Call>
void expect_refused(Call call, const std::string& field) {
  try {
    call();
    ADD_FAILURE() << "no exception for " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(MaxCommonDecay, BadInputThrows) {
  expect_refused([] { max_common_decay({}); }, "linearisations is empty");
  expect_refused(
      [] {
        max_common_decay({Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(3, 3)});
      },
      "linearisations[1] is 3x3, expected 2x2");
  expect_refused([] { max_common_decay({Eigen::MatrixXd::Constant(2, 2, std::nan(""))}); },
                 "linearisations[0] has non-finite");
  MaxDecayOptions o;
  o.max_sdps = 0;
  expect_refused([&] { max_common_decay({-Eigen::MatrixXd::Identity(2, 2)}, o); }, "max_sdps");
}

// ---- lyapunov_shape --------------------------------------------------------------------------

// The constraints of the problem hold for the result: decay LMIs (scale-free, through
// decay_rate), walls and box (a' P^-1 a <= b^2), excluded points; log det non-increasing and
// equal to the last entry of the history.
void expect_valid(const LyapunovShapeResult& r, const LyapunovShapeProblem& p) {
  ASSERT_TRUE(r.feasible) << r.detail;
  const Eigen::Index n = p.box_radii.size();
  ASSERT_EQ(r.P.rows(), n);
  EXPECT_TRUE(r.P.isApprox(r.P.transpose(), 0.0));
  const Eigen::MatrixXd W = r.P.inverse();
  for (Eigen::Index i = 0; i < n; ++i)
    EXPECT_LE(W(i, i), p.box_radii(i) * p.box_radii(i) * (1 + 1e-12)) << "box " << i;
  for (const HalfSpace& w : p.walls) EXPECT_LE(w.a.dot(W * w.a), w.b * w.b * (1 + 1e-12));
  for (const Eigen::VectorXd& d : p.excluded_points) EXPECT_GE(d.dot(r.P * d), 1.0 - 1e-12);
  if (!p.linearisations.empty()) {
    EXPECT_GE(r.decay_margin, -1e-7);
    EXPECT_NEAR(r.decay_margin, -(decay_rate(r.P, p.linearisations) + 2 * p.mu), 1e-12);
  }
  ASSERT_EQ(r.log_det_history.size(), std::size_t(r.iterations) + 1);
  for (std::size_t k = 1; k < r.log_det_history.size(); ++k)
    EXPECT_LE(r.log_det_history[k], r.log_det_history[k - 1]) << "step " << k;
  EXPECT_EQ(r.detail.find("rejected"), std::string::npos) << r.detail;  // MM alone was monotone
  EXPECT_NEAR(r.log_det, r.log_det_history.back(), 1e-12);
  EXPECT_NEAR(r.log_det, std::log(r.P.determinant()), 1e-9 * std::max(1.0, std::abs(r.log_det)));
}

LyapunovShapeProblem box_problem(const Eigen::VectorXd& r) {
  LyapunovShapeProblem p;
  p.box_radii = r;
  const Eigen::Index n = r.size();
  p.linearisations = {-Eigen::MatrixXd::Identity(n, n)};
  p.mu = 0.5;  // -I'P - P I + P = -P <= 0 for every P >= 0
  return p;
}

TEST(LyapunovShape, BoxOnlyGivesTheInscribedEllipsoid) {
  for (const Eigen::Vector3d& r :
       {Eigen::Vector3d(2.0, 0.5, 3.0), Eigen::Vector3d(1e-3, 1e3, 1.0)}) {
    const LyapunovShapeProblem p = box_problem(r);
    const LyapunovShapeResult res = lyapunov_shape(p);
    expect_valid(res, p);
    const Eigen::MatrixXd expected = r.cwiseAbs2().cwiseInverse().asDiagonal();
    // Entrywise relative to the diagonal: scaled by D = diag(r), D P D should be I.
    const Eigen::MatrixXd scaled = r.asDiagonal() * res.P * r.asDiagonal();
    EXPECT_NEAR((scaled - Eigen::MatrixXd::Identity(3, 3)).cwiseAbs().maxCoeff(), 0.0, 1e-6)
        << "r = " << r.transpose() << "\nP =\n"
        << res.P << "\nexpected\n"
        << expected;
    EXPECT_NEAR(res.log_det, std::log(expected.determinant()), 1e-6);
    EXPECT_TRUE(res.converged) << res.detail;
  }
}

// A rectangle rotated by 45 degrees, half-widths a along (1, 1)/sqrt 2 and b along (1, -1)/sqrt 2,
// in a larger box: the largest centred ellipse is R diag(1/a^2, 1/b^2) R' (Hadamard's inequality
// in the rectangle's frame). The box's objective tr(diag(r)^2 P) does not give it at once.
TEST(LyapunovShape, RotatedRectangleGivesItsInscribedEllipse) {
  const double a = 1.0, b = 0.4, h = std::numbers::sqrt2 / 2;
  LyapunovShapeProblem p;
  p.box_radii = Eigen::Vector2d(5.0, 2.0);
  for (const double sign : {1.0, -1.0}) {
    p.walls.push_back({sign * Eigen::Vector2d(h, h), a});
    p.walls.push_back({sign * Eigen::Vector2d(h, -h), b});
  }
  const LyapunovShapeResult res = lyapunov_shape(p);
  expect_valid(res, p);
  Eigen::Matrix2d R;
  R << h, h, h, -h;
  const Eigen::Matrix2d expected =
      R * Eigen::Vector2d(1 / (a * a), 1 / (b * b)).asDiagonal() * R.transpose();
  EXPECT_NEAR(res.log_det, std::log(expected.determinant()), 1e-5) << res.detail;
  EXPECT_LT((res.P - expected).norm(), 1e-3 * expected.norm()) << res.P;
  EXPECT_GE(res.iterations, 2);  // P_0 is not the optimum
  EXPECT_GT(res.log_det_history.front(), res.log_det + 0.01);
}

// An excluded point on the first axis inside the box: the semi-axis along it shrinks to the
// point's distance t (P_11 = 1/t^2, the point on the boundary), the other stays r_2; the area
// is pi t r_2 (det P = 1 / (t r_2)^2).
TEST(LyapunovShape, ExcludedPointOnAnAxisIsOnTheBoundary) {
  const double t = 0.5;
  LyapunovShapeProblem p = box_problem(Eigen::Vector2d(2.0, 1.0));
  p.excluded_points = {Eigen::Vector2d(t, 0.0)};
  const LyapunovShapeResult res = lyapunov_shape(p);
  expect_valid(res, p);
  const Eigen::VectorXd& d = p.excluded_points[0];
  EXPECT_GE(d.dot(res.P * d), 1.0 - 1e-7);
  EXPECT_LE(d.dot(res.P * d), 1.0 + 1e-6);  // tight
  EXPECT_NEAR(res.P(0, 0), 1 / (t * t), 1e-5);
  EXPECT_NEAR(res.log_det, -2 * std::log(t * 1.0), 1e-6);
}

// A non-normal A whose decay LMI is active: P = I is not a Lyapunov matrix, so the result is
// not the box's circle, and the decay holds at the rate demanded.
TEST(LyapunovShape, ActiveDecayConstraintHolds) {
  Eigen::MatrixXd A(2, 2);
  A << -1, 4, 0, -2;
  const MaxDecayResult best = max_common_decay({A});
  ASSERT_TRUE(best.feasible);
  LyapunovShapeProblem p;
  p.box_radii = Eigen::Vector2d(1.0, 1.0);
  p.linearisations = {A};
  p.mu = 0.8 * best.mu;
  const LyapunovShapeResult res = lyapunov_shape(p);
  expect_valid(res, p);
  EXPECT_LT(res.decay_margin, 1e-3);  // active: the rate demanded is (nearly) met exactly
  EXPECT_GT(res.log_det, 1e-3);       // smaller than the unit disc (log det 0)
  EXPECT_GE(res.iterations, 1);
}

// Three dimensions, every kind of constraint, states in very different units.
TEST(LyapunovShape, EveryConstraintTogetherInThreeDimensions) {
  Eigen::MatrixXd A1(3, 3), A2(3, 3);
  A1 << -1, 2e-3, 0, 100, -2, 50, 0, 0, -0.5;
  A2 << -1.5, 1e-3, 0, 200, -1, 20, 0, 0, -0.7;
  const MaxDecayResult best = max_common_decay({A1, A2});
  ASSERT_TRUE(best.feasible) << best.detail;
  expect_certified(best, {A1, A2});
  LyapunovShapeProblem p;
  p.box_radii = Eigen::Vector3d(0.5, 100.0, 2.0);  // e.g. radians, millimetres, metres
  p.linearisations = {A1, A2};
  p.mu = 0.5 * best.mu;
  p.walls = {{Eigen::Vector3d(1, 0.01, 0), 0.3}, {Eigen::Vector3d(0, -0.005, 1), 1.0}};
  p.excluded_points = {Eigen::Vector3d(0.2, 20, -0.5), Eigen::Vector3d(-0.3, 0, 0.8)};
  const LyapunovShapeResult res = lyapunov_shape(p);
  expect_valid(res, p);
  // At least one excluded point or wall is active (else the box would bound E).
  double tightest = 1e300;
  for (const auto& d : p.excluded_points) tightest = std::min(tightest, d.dot(res.P * d) - 1);
  for (const auto& w : p.walls)
    tightest = std::min(tightest, 1 - w.a.dot(res.P.inverse() * w.a) / (w.b * w.b));
  EXPECT_LT(tightest, 1e-5);
}

TEST(LyapunovShape, InfeasibleProblemsAreReported) {
  LyapunovShapeProblem p;
  p.box_radii = Eigen::Vector2d(1.0, 1.0);
  p.linearisations = no_common_lyapunov_function();
  LyapunovShapeResult r = lyapunov_shape(p);
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.P.size(), 0);
  EXPECT_NE(r.detail.find("infeasible"), std::string::npos) << r.detail;

  // A faster decay than the slowest mode allows.
  p.linearisations = {damped_rotation(1.0, 2.0)};
  p.mu = 1.5;
  r = lyapunov_shape(p);
  EXPECT_FALSE(r.feasible) << r.detail;

  // An excluded point at the equilibrium.
  p.mu = 0.5;
  p.excluded_points = {Eigen::Vector2d::Zero()};
  r = lyapunov_shape(p);
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.sdps, 0);
  EXPECT_NE(r.detail.find("excluded_points[0] is the equilibrium"), std::string::npos) << r.detail;

  // A tiny wall next to an excluded point is feasible (P only grows).
  p.excluded_points = {Eigen::Vector2d(1e-3, 0)};
  p.walls = {{Eigen::Vector2d(0, 1), 1e-3}};
  r = lyapunov_shape(p);
  EXPECT_TRUE(r.feasible) << r.detail;
}

TEST(LyapunovShape, BadInputThrowsNamingTheField) {
  const LyapunovShapeProblem good = box_problem(Eigen::Vector2d(1.0, 2.0));
  auto refused = [&](auto edit, const std::string& field, LyapunovShapeOptions o = {}) {
    LyapunovShapeProblem p = good;
    edit(p);
    expect_refused([&] { lyapunov_shape(p, o); }, field);
  };
  refused([](auto& p) { p.box_radii = Eigen::VectorXd(); }, "box_radii is empty");
  refused([](auto& p) { p.box_radii(1) = 0.0; }, "box_radii[1]");
  refused([](auto& p) { p.box_radii(0) = std::nan(""); }, "box_radii[0]");
  refused([](auto& p) { p.linearisations.push_back(Eigen::MatrixXd::Zero(3, 3)); },
          "linearisations[1] is 3x3");
  refused([](auto& p) { p.linearisations[0](0, 1) = INFINITY; },
          "linearisations[0] has non-finite");
  refused([](auto& p) { p.mu = -0.1; }, "mu");
  refused([](auto& p) { p.walls = {{Eigen::Vector2d(1, 0), 0.0}}; }, "walls[0].b");
  refused(
      [](auto& p) {
        p.walls = {{Eigen::Vector2d(1, 0), 1.0}, {Eigen::Vector2d(0, 0), 1.0}};
      },
      "walls[1].a");
  refused([](auto& p) { p.walls = {{Eigen::Vector3d(1, 0, 0), 1.0}}; }, "walls[0].a has size 3");
  refused([](auto& p) { p.excluded_points = {Eigen::Vector3d(1, 0, 0)}; },
          "excluded_points[0] has size 3");
  refused([](auto& p) { p.excluded_points = {Eigen::Vector2d(NAN, 0)}; },
          "excluded_points[0] has non-finite");
  LyapunovShapeOptions o;
  o.tolerance = 0.0;
  refused([](auto&) {}, "options.tolerance", o);
  o = {};
  o.sdp.max_iterations = 0;
  refused([](auto&) {}, "sdp.max_iterations", o);
}

}  // namespace
}  // namespace slvs::verify
