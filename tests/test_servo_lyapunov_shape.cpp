// The servo loop's candidates by semidefinite programming (verify/servo_lyapunov_shape.hpp):
// the largest common decay rate (CSDP) against the derivative-free robust P (NLopt) on the same
// linearisations, and the shape P whose level set is bounded by the sampled failures.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/LU>

#include <slvs/verify/certify_servo.hpp>
#include <slvs/verify/lyapunov.hpp>
#include <slvs/verify/servo_lyapunov_shape.hpp>

#include "scenario_builders.hpp"

namespace slvs {
namespace {

const std::vector<ServoParameterRange> kCell = {{ServoParameter::kFxScale, 0.95, 1.0},
                                                {ServoParameter::kU0Offset, -5.0, 0.0}};

std::vector<Eigen::MatrixXd> corner_linearisations(const ServoIntervalModel& model) {
  std::vector<Eigen::MatrixXd> As;
  for (double fx : {0.95, 0.975, 1.0})
    for (double u0 : {-5.0, -2.5, 0.0}) {
      const ServoPoint pt = model.evaluate(model.desired_plane(), Eigen::Vector2d(fx, u0), true);
      EXPECT_TRUE(pt.defined);
      As.push_back(pt.jac_f.leftCols(3));
    }
  return As;
}

TEST(ServoSdpP, LargestCommonDecayIsAtLeastTheDerivativeFreeOne) {
  const ServoIntervalModel model(testing::decoupled_taught_scenario(),
                                 {ServoParameter::kFxScale, ServoParameter::kU0Offset});
  const std::vector<Eigen::MatrixXd> As = corner_linearisations(model);
  const ServoShapeResult sdp = servo_sdp_P(As);
  ASSERT_GT(sdp.mu, 0.0) << sdp.detail;
  // The SDP's P certifies its rate on every linearisation ...
  EXPECT_LE(decay_rate(sdp.P, As), -2.0 * sdp.mu * (1.0 - 1e-6));
  // ... and NLopt's search on the largest eigenvalue does not beat it (up to its tolerance).
  const Eigen::MatrixXd P0 = solve_lyapunov(As[4], Eigen::Matrix3d::Identity());
  const Eigen::MatrixXd Pr = robust_lyapunov(P0, As, 6000, 1);
  EXPECT_GE(-decay_rate(Pr, As) / 2.0, 0.0);
  EXPECT_LE(-decay_rate(Pr, As) / 2.0, sdp.mu * (1.0 + 1e-3));
}

// The shape P's unit level set is bounded by the sampled failures: the falsification bound of
// V = (x - x_d)' P (x - x_d) is close to 1 (none inside far below it), and the volume of
// {V <= bound} exceeds the robust P's. Measured here: bound 0.98, volume 1.3e4 times the robust
// P's (whose bound is a spot loss along a direction that P stretches); on a central cell of the
// target box 2.3 times (docs/certify.md section 3).
TEST(ServoShapeP, LevelSetIsBoundedByTheSampledFailuresAndLarger) {
  auto volume_at_bound = [](PChoice choice, double& bound) {
    ServoCertifyOptions o;
    o.p_choice = choice;
    o.certify.work_budget = 2000;  // the candidate and the falsification are what is measured
    const ServoCertificate c = certify_servo(testing::decoupled_taught_scenario(), kCell, o);
    bound = c.result.falsification_bound;
    return std::pow(bound, 1.5) / std::sqrt(c.candidate.P.determinant());
  };
  double shape_bound = 0.0, robust_bound = 0.0;
  const double shape = volume_at_bound(PChoice::kShape, shape_bound);
  const double robust = volume_at_bound(PChoice::kRobust, robust_bound);
  EXPECT_GT(shape_bound, 0.5);
  EXPECT_LT(shape_bound, 1.0 + 1e-9);  // the sampled invalid points bound it
  EXPECT_GT(shape, robust);
  std::printf("shape: bound %.4g, volume ratio to the robust P's %.3g\n", shape_bound,
              shape / robust);
}

}  // namespace
}  // namespace slvs
