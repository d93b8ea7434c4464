// docs/math.md section 7, items 1, 2, 3 and 5, against CVODE at rtol 1e-10 (closed forms to 1e-6),
// plus the agreement of the full-pose and reduced planar plants, and of discrete and
// continuous time as the period shrinks.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <slvs/servo/simulate.hpp>

namespace slvs {
namespace {

Scenario precise_scenario(FeatureSetKind features) {
  Scenario s;
  s.task.features = features;
  s.task.initial_position = Eigen::Vector3d(0.05, -0.03, -1.0);
  s.task.initial_rotation_deg = Eigen::Vector3d(20.0, -15.0, 0.0);
  s.task.desired_depth = 0.6;
  s.controller.gain = 0.8;
  s.simulation.rtol = 1e-10;
  s.simulation.atol = 1e-12;
  s.simulation.tolerance = 1e-12;  // run to t_final
  s.simulation.t_final = 6.0;
  s.simulation.period = 0.05;
  return s;
}

double tan_tilt(const PlaneDepth<double>& p) {
  return std::hypot(p.alpha, p.beta);
}

// Item 1: decoupled features with L*: sin(theta(t)) = sin(theta0) exp(-lambda t), rotation about a
// fixed axis, and gamma(t) = Z* + (r/r0)(gamma0 - Z*) + Z* r (theta - theta0), r = tan(theta),
// the solution of dgamma/dt = -lambda((gamma - Z*) + gamma r^2) (derived in docs/math.md).
// Returns the smallest depth gamma seen.
double check_decoupled_desired_closed_form(const Eigen::Vector3d& position,
                                           const Eigen::Vector3d& rotation_deg) {
  Scenario s = precise_scenario(FeatureSetKind::kDecoupled);
  s.controller.interaction = InteractionChoice::kDesired;
  s.task.initial_position = position;
  s.task.initial_rotation_deg = rotation_deg;
  const ServoSystem sys = build_servo_system(s);
  const SimulationResult r = simulate(sys);
  EXPECT_EQ(r.summary.reason, slvs::StopReason::kTimeLimit);
  EXPECT_GT(r.samples.size(), 100u);
  const double lambda = s.controller.gain, Zs = s.task.desired_depth;
  const PlaneDepth<double> p0 = r.samples.front().plane;
  const double r0 = tan_tilt(p0), th0 = std::atan(r0);
  const Eigen::Vector2d w0 = Eigen::Vector2d(p0.alpha, p0.beta) / r0;
  EXPECT_GT(th0, 0.3);  // a real tilt to start from
  double min_gamma = p0.gamma;
  for (const auto& sample : r.samples) {
    const double t = sample.t;
    const PlaneDepth<double>& p = sample.plane;
    const double rr = tan_tilt(p), th = std::atan(rr);
    EXPECT_NEAR(std::sin(th), std::sin(th0) * std::exp(-lambda * t), 1e-6) << "t = " << t;
    if (rr > 1e-4) {
      const Eigen::Vector2d w = Eigen::Vector2d(p.alpha, p.beta) / rr;
      EXPECT_NEAR((w - w0).norm(), 0.0, 1e-6) << "t = " << t;
    }
    const double gamma = Zs + (rr / r0) * (p0.gamma - Zs) + Zs * rr * (th - th0);
    EXPECT_NEAR(p.gamma, gamma, 1e-6) << "t = " << t;
    min_gamma = std::min(min_gamma, p.gamma);
  }
  return min_gamma;
}

TEST(ClosedForms, DecoupledWithDesiredInteractionRotatesAboutAFixedAxis) {
  check_decoupled_desired_closed_form({0.05, -0.03, -1.0}, {20.0, -15.0, 0.0});
}

// Starting near Z* with a large tilt, gamma(t) - Z* ~ r ((gamma0 - Z*)/r0 - Z* theta0) < 0 late
// on: the depth undershoots Z* (here by about 7 mm).
TEST(ClosedForms, DecoupledWithDesiredInteractionUndershootsTheDepth) {
  const double min_gamma =
      check_decoupled_desired_closed_form({0.0, 0.0, -0.62}, {28.0, 18.0, 0.0});
  EXPECT_LT(min_gamma, 0.6 - 5e-3);
}

// Item 2: decoupled features with the current L on 3 DOF: e(t) = e0 exp(-lambda t) exactly.
TEST(ClosedForms, DecoupledWithCurrentInteractionDecaysExponentially) {
  Scenario s = precise_scenario(FeatureSetKind::kDecoupled);
  s.controller.interaction = InteractionChoice::kCurrent;
  const ServoSystem sys = build_servo_system(s);
  const SimulationResult r = simulate(sys);
  ASSERT_GT(r.samples.size(), 100u);
  const Eigen::VectorXd e0 = r.samples.front().evaluation.e;
  ASSERT_GT(e0.norm(), 0.3);
  for (const auto& sample : r.samples) {
    const Eigen::VectorXd expected = e0 * std::exp(-s.controller.gain * sample.t);
    EXPECT_LT((sample.evaluation.e - expected).cwiseAbs().maxCoeff(), 1e-6) << "t = " << sample.t;
  }
}

// Item 3: a focal error alone (true f = k f^) leaves the final orientation exact and scales the
// final depth by k when s* comes from the model; the loop converges for any k > 0.
struct FocalCase {
  FeatureSetKind features;
  double ratio;
};

class FocalError : public ::testing::TestWithParam<FocalCase> {};

TEST_P(FocalError, FinalDepthScalesWithTheFocalRatio) {
  const FocalCase c = GetParam();
  Scenario s = precise_scenario(c.features);
  s.task.desired = DesiredSource::kModel;
  s.task.initial_position = Eigen::Vector3d(0.02, -0.01, -1.2);  // spots in the image for k = 3
  s.task.initial_rotation_deg = Eigen::Vector3d(10.0, -8.0, 0.0);
  s.task.desired_depth = 0.5;
  s.errors.fx_scale = s.errors.fy_scale = c.ratio;
  s.controller.gain = 2.0;
  s.simulation.tolerance = 1e-10;
  s.simulation.t_final = 80.0;
  const ServoSystem sys = build_servo_system(s);
  const SimulationResult r = simulate(sys, {PlantKind::kFullPose, false});
  ASSERT_TRUE(r.summary.converged) << to_string(r.summary.reason) << " " << r.summary.detail;
  EXPECT_LT(r.summary.final_tilt_deg, 1e-6);
  EXPECT_NEAR(r.summary.final_depth, c.ratio * s.task.desired_depth, 1e-6);
}

std::vector<FocalCase> focal_cases() {
  std::vector<FocalCase> cases;
  for (FeatureSetKind f :
       {FeatureSetKind::kPlane3d, FeatureSetKind::kPoints, FeatureSetKind::kPointsCombination,
        FeatureSetKind::kAreaAngles, FeatureSetKind::kDecoupled, FeatureSetKind::kRobust})
    for (double k : {0.3, 0.5, 0.8, 1.25, 2.0, 3.0}) cases.push_back({f, k});
  return cases;
}

INSTANTIATE_TEST_SUITE_P(SetsAndRatios, FocalError, ::testing::ValuesIn(focal_cases()),
                         [](const auto& info) {
                           return std::string(to_string(info.param.features)) + "_ratio_" +
                                  std::to_string(int(std::lround(info.param.ratio * 100)));
                         });

// Item 5: the robust set ends parallel to the plane under any rigid misalignment of a parallel
// cross and any principal-point error, with s* from the model; points and decoupled are biased.
Scenario misaligned(FeatureSetKind features, const Eigen::Vector3d& rot_deg,
                    const Eigen::Vector3d& trans, double du, double dv) {
  Scenario s = precise_scenario(features);
  s.task.desired = DesiredSource::kModel;
  s.errors.sensor_rotation_deg = rot_deg;
  s.errors.sensor_translation = trans;
  s.errors.u0_offset = du;
  s.errors.v0_offset = dv;
  s.controller.gain = 2.0;
  s.simulation.tolerance = 1e-10;
  s.simulation.t_final = 40.0;
  return s;
}

TEST(ClosedForms, RobustSetHasZeroFinalTiltUnderMisalignment) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 12; ++i) {
    const Eigen::Vector3d rot(5.0 * u(rng), 5.0 * u(rng), 5.0 * u(rng));
    const Eigen::Vector3d trans(0.02 * u(rng), 0.02 * u(rng), 0.02 * u(rng));
    const double du = 40.0 * u(rng), dv = 40.0 * u(rng);
    const ServoSystem sys =
        build_servo_system(misaligned(FeatureSetKind::kRobust, rot, trans, du, dv));
    const SimulationResult r = simulate(sys, {PlantKind::kFullPose, false});
    ASSERT_TRUE(r.summary.converged) << "case " << i << ": " << to_string(r.summary.reason);
    EXPECT_LT(r.summary.final_tilt_deg, 1e-6) << "case " << i;
  }
}

// Points and decoupled are biased by a misalignment (the decoupled bias is pinned by the next
// test and by Equilibrium.MisalignmentSeparatesConvergedBiasedAndStalled).
TEST(ClosedForms, PointsAndDecoupledAreBiasedByMisalignment) {
  const Eigen::Vector3d rot(0.1, 0.05, 0.0), trans(0.002, 0.0, 0.0);
  for (FeatureSetKind f :
       {FeatureSetKind::kRobust, FeatureSetKind::kPoints, FeatureSetKind::kDecoupled}) {
    Scenario s = misaligned(f, rot, trans, 0.0, 0.0);
    s.task.initial_rotation_deg = Eigen::Vector3d(10.0, -8.0, 0.0);
    const ServoSystem sys = build_servo_system(s);
    const SimulationResult r = simulate(sys, {PlantKind::kFullPose, true});
    // The 8-coordinate points set cannot cancel e under misalignment: it settles where
    // L*^+ e = 0 (time limit, screw ~ 0) instead of converging.
    if (f == FeatureSetKind::kPoints) {
      EXPECT_EQ(r.summary.reason, slvs::StopReason::kTimeLimit);
      EXPECT_LT(r.samples.back().evaluation.v_applied.norm(), 1e-8);
    } else {
      ASSERT_TRUE(r.summary.converged) << to_string(f) << ": " << to_string(r.summary.reason);
    }
    if (f == FeatureSetKind::kRobust)
      EXPECT_LT(r.summary.final_tilt_deg, 1e-6);
    else
      EXPECT_GT(r.summary.final_tilt_deg, 0.5) << to_string(f);
  }
}

// Item 5, the decoupled bias: a laser direction error u_x/u_z = delta = tan(phi) (the cross
// rotated by phi about y) shifts every spot like a principal-point offset delta; s* from the
// model, the decoupled set settles where 1/x1 + 1/x3 = 0 with x1 = L/Z1 + delta,
// x3 = -L/Z3 + delta, i.e. L/Z1 - L/Z3 = -2 delta: Z1 - Z3 = 2 delta Z^2 / L, a tilt
// alpha = (Z1 - Z3)/(2L) = delta Z^2 / L^2 to first order. 0.1 deg at Z* = 0.6 m, L = 0.1 m:
// delta = 1.745e-3, alpha = 0.0628, 3.595 deg (not 2 deg). The next order is -(delta Z / L)^2
// relative (solving the exact equations gives 3.5949 deg, 1.1e-4 below); the tolerance is twice
// that. The simulation stops at |e| < 1e-10, which moves the tilt by less than 1e-7 deg.
TEST(ClosedForms, DecoupledTiltUnderCrossRotationIsDeltaZSquaredOverLSquared) {
  for (const double phi_deg : {0.1, 0.2}) {
    Scenario s = misaligned(FeatureSetKind::kDecoupled, Eigen::Vector3d(0.0, phi_deg, 0.0),
                            Eigen::Vector3d::Zero(), 0.0, 0.0);
    s.task.initial_rotation_deg = Eigen::Vector3d(10.0, -8.0, 0.0);
    const SimulationResult r = simulate(build_servo_system(s), {PlantKind::kFullPose, false});
    ASSERT_TRUE(r.summary.converged) << to_string(r.summary.reason);
    const double L = s.sensor.half_width, Z = s.task.desired_depth;
    const double delta = std::tan(phi_deg * kDegToRad);
    const double first_order_deg = std::atan(delta * Z * Z / (L * L)) / kDegToRad;
    const double second_order = (delta * Z / L) * (delta * Z / L);
    EXPECT_NEAR(r.summary.final_tilt_deg, first_order_deg, 2 * second_order * first_order_deg)
        << "phi = " << phi_deg << " deg";
    if (phi_deg == 0.1) {
      EXPECT_NEAR(first_order_deg, 3.595, 5e-4);  // the number docs/math.md gives
    }
  }
}

// The full-pose plant and the reduced planar model in (alpha, beta, gamma) agree.
TEST(Plants, FullPoseAndPlanarModelsAgree) {
  for (FeatureSetKind f : {FeatureSetKind::kDecoupled, FeatureSetKind::kPoints,
                           FeatureSetKind::kRobust, FeatureSetKind::kAreaAngles}) {
    Scenario s = precise_scenario(f);
    s.controller.interaction = InteractionChoice::kMean;
    s.errors.sensor_rotation_deg = Eigen::Vector3d(0.1, -0.1, 0.05);
    s.errors.fx_scale = 1.05;
    s.errors.u0_offset = 3.0;
    s.errors.hand_eye_rotation_deg = Eigen::Vector3d(0.0, 0.0, 20.0);
    const ServoSystem sys = build_servo_system(s);
    const SimulationResult full = simulate(sys, {PlantKind::kFullPose, true});
    const SimulationResult planar = simulate(sys, {PlantKind::kPlanar, true});
    EXPECT_EQ(full.summary.reason, planar.summary.reason)
        << to_string(f) << ": " << full.summary.detail << " / " << planar.summary.detail;
    ASSERT_EQ(full.samples.size(), planar.samples.size()) << to_string(f);
    for (std::size_t i = 0; i < full.samples.size(); ++i) {
      const PlaneDepth<double>& a = full.samples[i].plane;
      const PlaneDepth<double>& b = planar.samples[i].plane;
      // Sample times are the output grid, except the last one (an event located by each run).
      ASSERT_NEAR(full.samples[i].t, planar.samples[i].t,
                  i + 1 < full.samples.size() ? 1e-12 : 1e-6);
      EXPECT_NEAR(a.alpha, b.alpha, 1e-7) << to_string(f) << " t = " << full.samples[i].t;
      EXPECT_NEAR(a.beta, b.beta, 1e-7);
      EXPECT_NEAR(a.gamma, b.gamma, 1e-7);
    }
    EXPECT_NEAR(full.summary.final_tilt_deg, planar.summary.final_tilt_deg, 1e-5);
    EXPECT_NEAR(full.summary.final_depth, planar.summary.final_depth, 1e-7);
  }
}

// Discrete time (zero-order hold, SE(3) exponential) tends to continuous time as T -> 0, at
// first order in T.
TEST(Plants, DiscreteTendsToContinuousAsThePeriodShrinks) {
  Scenario s = precise_scenario(FeatureSetKind::kDecoupled);
  s.controller.interaction = InteractionChoice::kCurrent;
  s.simulation.t_final = 2.0;
  s.simulation.period = 0.005;
  const SimulationResult cont = simulate(build_servo_system(s));
  auto continuous_at = [&](double t) {
    for (const auto& x : cont.samples)
      if (std::abs(x.t - t) < 1e-9) return x.pose;
    ADD_FAILURE() << "no continuous sample at " << t;
    return Pose<double>{};
  };
  std::vector<double> errors;
  for (double T : {0.04, 0.02, 0.01, 0.005}) {
    Scenario d = s;
    d.simulation.mode = SimulationMode::kDiscrete;
    d.simulation.period = T;
    const SimulationResult disc = simulate(build_servo_system(d));
    double worst = 0.0;
    for (const auto& x : disc.samples) {
      if (std::fmod(x.t + 1e-9, 0.04) > 1e-6) continue;  // common times
      const Pose<double> c = continuous_at(x.t);
      worst = std::max(
          {worst, (x.pose.p - c.p).norm(), so3_log<double>(c.R.transpose() * x.pose.R).norm()});
    }
    errors.push_back(worst);
  }
  for (std::size_t i = 1; i < errors.size(); ++i) {
    const double ratio = errors[i - 1] / errors[i];
    EXPECT_GT(ratio, 1.7) << "halving T should roughly halve the gap";
    EXPECT_LT(ratio, 2.3);
  }
  EXPECT_LT(errors.back(), 5e-3);
}

}  // namespace
}  // namespace slvs
