// Equilibria and local stability (analysis/), including docs/math.md section 7 items 4 (hand-eye
// rotation error) and 6 (curvature), and the stall of the 8-coordinate points set.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include <slvs/analysis/stability.hpp>

namespace slvs {
namespace {

Scenario base() {
  Scenario s;
  s.task.initial_position = Eigen::Vector3d(0.05, -0.03, -1.0);
  s.task.initial_rotation_deg = Eigen::Vector3d(20.0, -15.0, 0.0);
  s.simulation.t_final = 30.0;
  return s;
}

struct Analysis {
  EquilibriumResult eq;
  StabilityResult st;
};

Analysis analyse(const Scenario& s) {
  const ServoSystem sys = build_servo_system(s);
  Analysis a;
  a.eq = find_equilibrium(sys);
  a.st = local_stability(sys, a.eq);
  return a;
}

// Perfect conditions, decoupled + L*: the root is the goal and J = -lambda I (docs/math.md 7.1
// at w = 0: tilt block I + w w' = I, depth row (alpha gamma, beta gamma, 1) = (0, 0, 1)).
TEST(Equilibrium, PerfectDecoupledIsTheGoalWithEigenvaluesMinusLambda) {
  Scenario s = base();
  s.controller.gain = 0.7;
  const Analysis a = analyse(s);
  ASSERT_TRUE(a.eq.found);
  EXPECT_EQ(a.eq.kind, slvs::EquilibriumKind::kConverged);
  EXPECT_EQ(a.eq.method, slvs::EquilibriumMethod::kPlanarNewton);
  EXPECT_LT(std::abs(a.eq.tilt_deg), 1e-9);
  EXPECT_LT(std::abs(a.eq.depth_error), 1e-9);
  EXPECT_LT(a.eq.full_pose_screw_norm, 1e-9);
  EXPECT_EQ(a.st.verdict, slvs::StabilityVerdict::kStable);
  ASSERT_EQ(a.st.eigenvalues.size(), 3u);
  for (const auto& e : a.st.eigenvalues) {
    EXPECT_NEAR(e.real(), -0.7, 1e-7);
    EXPECT_NEAR(e.imag(), 0.0, 1e-7);
  }
  // The autodiff Jacobian agrees with central differences (h = 1e-6: error ~ h^2 + eps/h).
  EXPECT_LT(a.st.jacobian_check_error, 1e-7);
}

// Focal error k, s* from the model: the root is the parallel plane at k Z* (docs/math.md 7.3); for
// the decoupled set with L*, s~ = s / k, so J = -(lambda / k) I.
TEST(Equilibrium, FocalErrorMovesTheRootToKTimesTheDepth) {
  for (double k : {0.7, 1.3}) {
    Scenario s = base();
    s.task.desired = DesiredSource::kModel;
    s.errors.fx_scale = s.errors.fy_scale = k;
    const Analysis a = analyse(s);
    ASSERT_TRUE(a.eq.found) << k;
    EXPECT_EQ(a.eq.kind, slvs::EquilibriumKind::kConverged);
    EXPECT_LT(std::abs(a.eq.tilt_deg), 1e-9);
    EXPECT_NEAR(a.eq.depth_error, (k - 1.0) * s.task.desired_depth, 1e-9);
    EXPECT_EQ(a.st.verdict, slvs::StabilityVerdict::kStable);
    for (const auto& e : a.st.eigenvalues) EXPECT_NEAR(e.real(), -1.0 / k, 1e-7) << k;
  }
}

// The plane (alpha, beta, gamma) where the decoupled features of the cross misaligned by the
// rotation vector rot_deg and the translation t equal s* = (0, 0, Z*) (s* from the model), solved
// here from the closed forms alone, independently of the toolkit's code: the true laser k
// (origin R O_k + t, direction R e_z) meets Z = a X + b Y + g at
// mu = (a O_x + b O_y + g - O_z) / (u_z - a u_x - b u_y), its image is (X/Z, Y/Z), and
// s = ((1/x1 + 1/x3)/2, (1/y2 + 1/y4)/2, (L/4)(1/x1 - 1/x3 + 1/y2 - 1/y4)) (docs/math.md
// section 5). Newton's method with a central-difference Jacobian, to steps below 1e-15.
Eigen::Vector3d decoupled_misaligned_root(const Eigen::Vector3d& rot_deg, const Eigen::Vector3d& t,
                                          double L, double Zs) {
  const double angle = rot_deg.norm() * kDegToRad;
  const Eigen::Matrix3d R = angle > 0
                                ? Eigen::AngleAxisd(angle, rot_deg.normalized()).toRotationMatrix()
                                : Eigen::Matrix3d::Identity();
  const Eigen::Vector3d origins[4] = {{L, 0, 0}, {0, L, 0}, {-L, 0, 0}, {0, -L, 0}};
  const Eigen::Vector3d u = R * Eigen::Vector3d::UnitZ();
  auto residual = [&](const Eigen::Vector3d& x) {
    double inv[4];
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d O = R * origins[k] + t;
      const double mu =
          (x(0) * O.x() + x(1) * O.y() + x(2) - O.z()) / (u.z() - x(0) * u.x() - x(1) * u.y());
      const Eigen::Vector3d P = O + mu * u;
      inv[k] = k % 2 == 0 ? P.z() / P.x() : P.z() / P.y();  // 1/x1, 1/y2, 1/x3, 1/y4
    }
    return Eigen::Vector3d((inv[0] + inv[2]) / 2, (inv[1] + inv[3]) / 2,
                           L / 4 * (inv[0] - inv[2] + inv[1] - inv[3]) - Zs);
  };
  Eigen::Vector3d x(0, 0, Zs);
  for (int it = 0; it < 50; ++it) {
    Eigen::Matrix3d J;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d h = 1e-7 * Eigen::Vector3d::Unit(j);
      J.col(j) = (residual(x + h) - residual(x - h)) / 2e-7;
    }
    const Eigen::Vector3d step = J.partialPivLu().solve(residual(x));
    x -= step;
    if (step.norm() < 1e-15) break;
  }
  return x;
}

// Under a small misalignment with s* from the model: robust cancels e at zero tilt; decoupled
// cancels e at a tilt (about delta Z^2/L^2 + t Z/L^2, docs/math.md section 7 item 5); the
// 8-coordinate points set cannot cancel e and stalls where L*^+ e = 0 with e != 0 - a different
// outcome, reported as such.
TEST(Equilibrium, MisalignmentSeparatesConvergedBiasedAndStalled) {
  Scenario s = base();
  s.task.desired = DesiredSource::kModel;
  s.errors.sensor_rotation_deg = Eigen::Vector3d(0.1, 0.05, 0.0);
  s.errors.sensor_translation = Eigen::Vector3d(0.002, 0.0, 0.0);
  s.task.features = FeatureSetKind::kRobust;
  const Analysis robust = analyse(s);
  ASSERT_TRUE(robust.eq.found);
  EXPECT_EQ(robust.eq.kind, slvs::EquilibriumKind::kConverged);
  EXPECT_LT(robust.eq.tilt_deg, 1e-8);
  s.task.features = FeatureSetKind::kDecoupled;
  const Analysis decoupled = analyse(s);
  ASSERT_TRUE(decoupled.eq.found);
  EXPECT_EQ(decoupled.eq.kind, slvs::EquilibriumKind::kConverged);
  // To first order (docs/math.md section 7 item 5) the rotation about y shifts the x spots like
  // delta_y = tan(0.05 deg) and the 2 mm offset reads as a depth difference: alpha =
  // (Z^2 delta_y + Z t_x) / L^2 = 0.0314 + 0.12, and the rotation about x gives beta =
  // -Z^2 tan(0.1 deg) / L^2 = -0.0628: a tilt of 9.310 deg. The exact root is 9.308 deg. The
  // planar Newton stops at steps below 1e-11 (EquilibriumOptions), so its plane agrees with
  // the independent root to 1e-9 and its tilt to 1e-7 deg.
  const Eigen::Vector3d root = decoupled_misaligned_root(
      s.errors.sensor_rotation_deg, s.errors.sensor_translation, 0.1, s.task.desired_depth);
  const double root_tilt_deg = std::atan(std::hypot(root(0), root(1))) / kDegToRad;
  EXPECT_NEAR(root_tilt_deg, 9.308, 5e-4);  // the number the derivation gives
  EXPECT_NEAR(decoupled.eq.plane.alpha, root(0), 1e-9);
  EXPECT_NEAR(decoupled.eq.plane.beta, root(1), 1e-9);
  EXPECT_NEAR(decoupled.eq.plane.gamma, root(2), 1e-9);
  EXPECT_NEAR(decoupled.eq.tilt_deg, root_tilt_deg, 1e-7);
  s.task.features = FeatureSetKind::kPoints;
  const Analysis points = analyse(s);
  ASSERT_TRUE(points.eq.found);
  EXPECT_EQ(points.eq.kind, slvs::EquilibriumKind::kStalled);
  EXPECT_GT(points.eq.error_norm, 1e-3);
  EXPECT_LT(points.eq.screw_norm, 1e-9);
  EXPECT_EQ(points.st.verdict,
            slvs::StabilityVerdict::kStable);  // a stable stall: the loop really ends there
}

// docs/math.md 7.4: a hand-eye rotation phi about the optical axis turns the tilt block of the
// linearisation into -lambda Rot(phi): eigenvalues -lambda (cos phi +- i sin phi); stable iff
// phi < 90 deg.
TEST(Stability, HandEyeRotationNeedsLessThanNinetyDegrees) {
  for (double phi : {0.0, 30.0, 60.0, 85.0, 89.0, 91.0, 95.0, 120.0}) {
    Scenario s = base();
    s.errors.hand_eye_rotation_deg = Eigen::Vector3d(0.0, 0.0, phi);
    const ServoSystem sys = build_servo_system(s);
    EquilibriumOptions opt;
    opt.start_from_simulation = false;  // beyond 90 deg the loop never gets there
    const EquilibriumResult eq = find_equilibrium(sys, opt);
    ASSERT_TRUE(eq.found) << phi;
    const StabilityResult st = local_stability(sys, eq);
    const double c = std::cos(phi * kDegToRad);
    EXPECT_NEAR(st.max_real_part, -c, 1e-7) << phi;  // -c >= -1, the depth eigenvalue
    EXPECT_EQ(st.verdict,
              phi < 90.0 ? slvs::StabilityVerdict::kStable : slvs::StabilityVerdict::kUnstable)
        << phi;
    EXPECT_NEAR(st.min_interaction_real_part, c, 1e-7) << phi;
  }
}

// docs/math.md 7.6: along a section of curvature kappa (> 0 convex) at working distance Z0 the tilt
// gain becomes (1 + kappa Z0): a concave cylinder of radius R is locally stable only if R > Z0.
// The formula is first order in the spot offset L: the tolerance 2 (L/R)^2 covers the second-order
// terms (they reach 1.6 (L/R)^2 at R = 0.3 m, L = 0.1 m).
TEST(Stability, CylinderCurvatureScalesTheTiltGain) {
  const double Z0 = 0.6, L = 0.1;
  for (double R : {0.3, 0.5, 0.55, 0.65, 1.0, 2.0}) {
    for (bool concave : {false, true}) {
      if (concave && R < 0.5) continue;  // the camera would sit outside the cylinder
      Scenario s = base();
      s.surface.type = SurfaceType::kEllipticCylinder;
      s.surface.axis = Eigen::Vector3d::UnitY();
      s.surface.major_direction = Eigen::Vector3d::UnitZ();
      s.surface.radii = Eigen::Vector2d(R, R);
      s.surface.center = Eigen::Vector3d(0, 0, concave ? -R : R);
      s.task.initial_position = Eigen::Vector3d(0.0, 0.0, -0.65);
      s.task.initial_rotation_deg = Eigen::Vector3d(3.0, -4.0, 0.0);
      const ServoSystem sys = build_servo_system(s);
      EquilibriumOptions opt;
      opt.start_from_simulation = false;
      const EquilibriumResult eq = find_equilibrium(sys, opt);
      ASSERT_TRUE(eq.found) << R;
      EXPECT_EQ(eq.kind, slvs::EquilibriumKind::kConverged);
      const StabilityResult st = local_stability(sys, eq);
      ASSERT_EQ(st.model, slvs::StabilityModel::kFullPose);
      const double kappa = (concave ? -1.0 : 1.0) / R;
      const double predicted = 1.0 + kappa * Z0;
      // Eigenvalues: -1 (depth), -1 (tilt along the axis, no curvature), -(gain across it).
      double across = 0.0;
      int minus_one = 0;
      for (const auto& e : st.eigenvalues) {
        EXPECT_NEAR(e.imag(), 0.0, 1e-6);
        if (std::abs(e.real() + 1.0) < 1e-6 && minus_one < 2)
          ++minus_one;
        else
          across = -e.real();
      }
      EXPECT_EQ(minus_one, 2) << R;
      EXPECT_NEAR(across, predicted, 2.0 * (L / R) * (L / R))
          << (concave ? "concave" : "convex") << " R = " << R;
      EXPECT_EQ(st.verdict, (concave && R < Z0) ? slvs::StabilityVerdict::kUnstable
                                                : slvs::StabilityVerdict::kStable)
          << R;
    }
  }
}

}  // namespace
}  // namespace slvs

namespace slvs {
namespace {

// docs/math.md 7.6, second half. s* from the model (a plane), 4 epipolar coordinates of the cross:
// the null space of L*' is e ~ (1, -1, 1, -1) (spots 1, 3 against 2, 4), which is exactly what a
// cylinder's curvature across its axis produces, so the loop stalls with e != 0. With the cross at
// 45 deg to the axis every spot sees the same normal curvature, e ~ (1, 1, 1, 1) is cancelled by a
// depth change, and the task function vanishes.
Scenario cylinder_points(double axis_angle_deg) {
  Scenario s;
  s.task.features = FeatureSetKind::kPoints;
  s.task.point_coordinates = PointCoordinates::kEpipolar;
  s.task.desired = DesiredSource::kModel;
  s.surface.type = SurfaceType::kEllipticCylinder;
  const double a = axis_angle_deg * kDegToRad;
  s.surface.axis = Eigen::Vector3d(std::sin(a), std::cos(a), 0.0);
  s.surface.major_direction = Eigen::Vector3d::UnitZ();
  s.surface.radii = Eigen::Vector2d(1.0, 1.0);
  s.surface.center = Eigen::Vector3d(0, 0, 1.0);
  s.task.initial_position = Eigen::Vector3d(0, 0, -0.7);
  s.task.initial_rotation_deg = Eigen::Vector3d::Zero();
  s.simulation.t_final = 40.0;
  return s;
}

TEST(CurvedEquilibria, CylinderStallsTheFourCoordinatePointsSetUnlessAt45Degrees) {
  const ServoSystem along = build_servo_system(cylinder_points(0.0));
  const EquilibriumResult stall = find_equilibrium(along);
  ASSERT_TRUE(stall.found);
  EXPECT_EQ(stall.kind, slvs::EquilibriumKind::kStalled);
  EXPECT_GT(stall.error_norm, 1e-3);
  EXPECT_LT(stall.screw_norm, 1e-9);
  const Eigen::VectorXd e = evaluate_pose(along, stall.pose).e;
  const Eigen::Vector4d pattern = Eigen::Vector4d(1, -1, 1, -1).normalized();
  EXPECT_NEAR(std::abs(e.normalized().dot(pattern)), 1.0, 1e-9);  // e in the null space of L*'
  EXPECT_EQ(local_stability(along, stall).verdict,
            slvs::StabilityVerdict::kStable);  // the loop really ends there

  const ServoSystem diagonal = build_servo_system(cylinder_points(45.0));
  const EquilibriumResult cancel = find_equilibrium(diagonal);
  ASSERT_TRUE(cancel.found);
  EXPECT_EQ(cancel.kind, slvs::EquilibriumKind::kConverged);
  EXPECT_LT(cancel.error_norm, 1e-9);
}

// On a sphere the task function cancels on a continuum: rotating the equilibrium pose about the
// sphere's centre keeps e = 0.
TEST(CurvedEquilibria, SphereCancelsOnAContinuumOfPoses) {
  Scenario s = cylinder_points(0.0);
  s.surface.type = SurfaceType::kSphere;
  s.surface.radius = 1.0;
  const ServoSystem sys = build_servo_system(s);
  const EquilibriumResult eq = find_equilibrium(sys);
  ASSERT_TRUE(eq.found);
  EXPECT_EQ(eq.kind, slvs::EquilibriumKind::kConverged);
  const Eigen::Vector3d center = s.surface.center;
  for (const Eigen::Vector3d& w :
       {Eigen::Vector3d(0.17, 0.1, 0.0), Eigen::Vector3d(-0.3, 0.2, 0.5)}) {
    const Eigen::Matrix3d R = so3_exp<double>(w);
    const Pose<double> moved{R * eq.pose.R, center + R * (eq.pose.p - center)};
    const Evaluation ev = evaluate_pose(sys, moved);
    ASSERT_TRUE(ev.valid);
    EXPECT_LT(ev.e.norm(), 1e-9);
    EXPECT_LT(ev.v_command.norm(), 1e-9);
  }
}

// Points set, s* from the model, a 3 deg cross rotation and a 2 cm offset: the loop loses a spot
// and Newton drifts towards a plane at infinity (the screw decays like 1/depth there). A failed
// line search must not be reported as a root: either no equilibrium, or a genuine one.
TEST(Equilibrium, DriftTowardsInfinityIsNotARoot) {
  for (const double rotation : {3.0, 3.5}) {
    Scenario s = base();
    s.task.features = FeatureSetKind::kPoints;
    s.task.desired = DesiredSource::kModel;
    s.errors.sensor_rotation_deg = Eigen::Vector3d(0.0, rotation, 0.0);
    s.errors.sensor_translation = Eigen::Vector3d(0.02, 0.0, 0.0);
    const ServoSystem sys = build_servo_system(s);
    const EquilibriumResult eq = find_equilibrium(sys);
    if (!eq.found) continue;
    EXPECT_LT(eq.screw_norm, 1e-8) << rotation;
    EXPECT_LT(eq.depth, 10.0) << rotation;
  }
}

}  // namespace
}  // namespace slvs
