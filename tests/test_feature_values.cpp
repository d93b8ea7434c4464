// The value s of every laser feature set (docs/math.md section 5) at known planes, against values
// derived by hand from the ray-plane intersection and the pinhole camera, not from the code:
//
//   nominal cross (half-width L, lasers along z from (L,0,0), (0,L,0), (-L,0,0), (0,-L,0)) on the
//   plane Z = alpha X + beta Y + gamma (camera frame): spot k at (O_k,x, O_k,y, Z_k) with
//   Z1 = gamma + alpha L, Z2 = gamma + beta L, Z3 = gamma - alpha L, Z4 = gamma - beta L, so
//   p1 = (L/Z1, 0), p2 = (0, L/Z2), p3 = (-L/Z3, 0), p4 = (0, -L/Z4) and the pixels
//   (u0 + fx x, v0 + fy y). The true camera fx_scale k_x, u0_offset du makes the controller read
//   x~ = k_x x + du / fx (docs/math.md section 2).
//
// Tolerance: 1e-12 relative to max(1, |value|). The code reaches these values through a ray-plane
// intersection, a projection, a pixel and back and the feature formula: a few roundings of
// relative size 1.1e-16 each, amplified at most by 1/x ~ 10 here, i.e. below 1e-14. Any error in
// a formula (a sign, a factor, a missing term) is of the order of the value itself or, for the
// misalignment terms, of delta^2 ~ 1e-6: both far above 1e-12.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <slvs/servo/servo_system.hpp>

namespace slvs {
namespace {

constexpr double kL = 0.1;      // the default cross' half-width
constexpr double kZstar = 0.6;  // the default desired depth
constexpr double kRel = 1e-12;  // see the header

Scenario scenario_for(FeatureSetKind features, DesiredSource desired = DesiredSource::kModel) {
  Scenario s;  // default camera 640 x 480, f = 800, (u0, v0) = (320, 240); plane z_w = 0
  s.task.features = features;
  s.task.desired = desired;
  s.task.initial_position = Eigen::Vector3d(0.0, 0.0, -0.8);
  return s;
}

Evaluation at_plane(const ServoSystem& sys, double alpha, double beta, double gamma) {
  const Evaluation ev = evaluate_plane(sys, PlaneDepth<double>{alpha, beta, gamma});
  EXPECT_TRUE(ev.valid) << ev.invalid_reason;
  return ev;
}

void expect_values(const Eigen::VectorXd& got, const Eigen::VectorXd& expected,
                   const std::string& what) {
  ASSERT_EQ(got.size(), expected.size()) << what;
  for (int i = 0; i < got.size(); ++i)
    EXPECT_NEAR(got(i), expected(i), kRel * std::max(1.0, std::abs(expected(i))))
        << what << ", component " << i;
}

// The hand-derived image points of the nominal cross on a plane (header).
struct CrossImage {
  double x1, y2, x3, y4;  // p1 = (x1, 0), p2 = (0, y2), p3 = (x3, 0), p4 = (0, y4)
};
CrossImage nominal_image(double alpha, double beta, double gamma) {
  return {kL / (gamma + alpha * kL), kL / (gamma + beta * kL), -kL / (gamma - alpha * kL),
          -kL / (gamma - beta * kL)};
}

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(v.size());
  int i = 0;
  for (double x : v) out(i++) = x;
  return out;
}

// Planes seen from the desired pose region: fronto-parallel at Z*, fronto-parallel elsewhere,
// tilted.
struct PlaneCase {
  double alpha, beta, gamma;
};
const PlaneCase kPlanes[] = {
    {0.0, 0.0, kZstar}, {0.0, 0.0, 0.75}, {0.2, -0.15, 0.7}, {-0.3, 0.25, 0.55}};

// ---- perfect conditions -----------------------------------------------------------------------

TEST(FeatureValues, PixelsAreThePinholeProjectionsOfTheCross) {
  const ServoSystem sys = build_servo_system(scenario_for(FeatureSetKind::kPoints));
  for (const PlaneCase& pc : kPlanes) {
    const CrossImage c = nominal_image(pc.alpha, pc.beta, pc.gamma);
    const Evaluation ev = at_plane(sys, pc.alpha, pc.beta, pc.gamma);
    ASSERT_EQ(ev.pixels.size(), 4u);
    const Eigen::Vector2d expected[4] = {{320 + 800 * c.x1, 240},
                                         {320, 240 + 800 * c.y2},
                                         {320 + 800 * c.x3, 240},
                                         {320, 240 + 800 * c.y4}};
    for (int k = 0; k < 4; ++k)
      EXPECT_LT((ev.pixels[k] - expected[k]).norm(), kRel * 320) << "spot " << k + 1;
    // points (x, y of each spot) and along the epipolar lines (x1, y2, -x3, -y4).
    expect_values(ev.s, vec({c.x1, 0, 0, c.y2, c.x3, 0, 0, c.y4}), "points");
  }
  Scenario epi = scenario_for(FeatureSetKind::kPoints);
  epi.task.point_coordinates = PointCoordinates::kEpipolar;
  const ServoSystem sys_epi = build_servo_system(epi);
  for (const PlaneCase& pc : kPlanes) {
    const CrossImage c = nominal_image(pc.alpha, pc.beta, pc.gamma);
    expect_values(at_plane(sys_epi, pc.alpha, pc.beta, pc.gamma).s, vec({c.x1, c.y2, -c.x3, -c.y4}),
                  "points, epipolar");
  }
}

// Radial distortion moves the pixels, x_d = x (1 + k1 r^2 + k2 r^4), and the controller removes
// it (same distortion in its model): the features do not move.
TEST(FeatureValues, DistortedPixelsAndUndistortedFeatures) {
  Scenario s = scenario_for(FeatureSetKind::kPoints);
  s.camera.k1 = -0.2;
  s.camera.k2 = 0.05;
  const ServoSystem sys = build_servo_system(s);
  const double g = 0.7, x = kL / g, d = 1 + s.camera.k1 * x * x + s.camera.k2 * x * x * x * x;
  const Evaluation ev = at_plane(sys, 0, 0, g);
  EXPECT_NEAR(ev.pixels[0].x(), 320 + 800 * x * d, kRel * 320);
  EXPECT_NEAR(ev.pixels[1].y(), 240 + 800 * x * d, kRel * 320);
  // 20 Newton steps (quadratic convergence from x_d, |k1 r^2| < 0.01) reach the rounding level.
  expect_values(ev.s, vec({x, 0, 0, x, -x, 0, 0, -x}), "points through distortion");
}

// decoupled and plane3d equal the plane parameters: 1/x1 = Z1/L, so (1/x1 + 1/x3)/2 =
// (Z1 - Z3)/(2L) = alpha, and (L/4)(1/x1 - 1/x3 + 1/y2 - 1/y4) = (Z1 + Z2 + Z3 + Z4)/4 = gamma.
TEST(FeatureValues, DecoupledAndPlane3dArePlaneParameters) {
  for (FeatureSetKind f : {FeatureSetKind::kDecoupled, FeatureSetKind::kPlane3d}) {
    const ServoSystem sys = build_servo_system(scenario_for(f));
    expect_values(sys.s_star, vec({0, 0, kZstar}), std::string(to_string(f)) + " s*");
    for (const PlaneCase& pc : kPlanes)
      expect_values(at_plane(sys, pc.alpha, pc.beta, pc.gamma).s,
                    vec({pc.alpha, pc.beta, pc.gamma}), to_string(f));
  }
}

// points_combination: sigma_z = (x1 - x3 + y2 - y4)/4, sigma_x = (y2 + y4)/2,
// sigma_y = (x1 + x3)/2; at a parallel plane sigma = (L/Z, 0, 0).
TEST(FeatureValues, PointsCombination) {
  const ServoSystem sys = build_servo_system(scenario_for(FeatureSetKind::kPointsCombination));
  expect_values(sys.s_star, vec({kL / kZstar, 0, 0}), "s*");
  for (const PlaneCase& pc : kPlanes) {
    const CrossImage c = nominal_image(pc.alpha, pc.beta, pc.gamma);
    expect_values(at_plane(sys, pc.alpha, pc.beta, pc.gamma).s,
                  vec({(c.x1 - c.x3 + c.y2 - c.y4) / 4, (c.y2 + c.y4) / 2, (c.x1 + c.x3) / 2}),
                  "points_combination");
  }
}

// area_angles: a = |(p1 - p3) x (p2 - p4)|/2 = (x1 - x3)(y2 - y4)/2, a* = 2 L^2 / Z*^2 (the
// desired points), a_n = sqrt(a*/a) (= Z/Z* on a parallel plane, 1 at the desired depth);
// the angles atan((1/x1 + 1/x3)/2) = atan(alpha), atan(beta).
TEST(FeatureValues, AreaAnglesRatioIsOneAtTheDesiredDepth) {
  for (DesiredSource desired : {DesiredSource::kModel, DesiredSource::kTaught}) {
    const ServoSystem sys = build_servo_system(scenario_for(FeatureSetKind::kAreaAngles, desired));
    EXPECT_NEAR(std::get<AreaAnglesFeatures>(sys.features).reference_area,
                2 * kL * kL / (kZstar * kZstar), kRel);
    expect_values(sys.s_star, vec({1, 0, 0}), "s*");
    expect_values(at_plane(sys, 0, 0, kZstar).e, vec({0, 0, 0}), "e at the desired plane");
    for (const PlaneCase& pc : kPlanes) {
      const CrossImage c = nominal_image(pc.alpha, pc.beta, pc.gamma);
      const double a = (c.x1 - c.x3) * (c.y2 - c.y4) / 2;
      expect_values(at_plane(sys, pc.alpha, pc.beta, pc.gamma).s,
                    vec({std::sqrt(2 * kL * kL / (kZstar * kZstar) / a), std::atan(pc.alpha),
                         std::atan(pc.beta)}),
                    "area_angles");
    }
    expect_values(at_plane(sys, 0, 0, 0.75).s, vec({0.75 / kZstar, 0, 0}), "parallel at 0.75");
  }
}

// robust: the diagonals are the image axes, so c = 0 and t = x1 / (x1 - x3) = Z3 / (Z1 + Z3):
// rho13 = 2t - 1 = (Z3 - Z1)/(Z1 + Z3) = -alpha L / gamma, rho24 = -beta L / gamma, and
// 1/d = 2 / (x1 - x3 + y2 - y4) (= gamma / (2L) on a parallel plane).
TEST(FeatureValues, RobustIsZeroOnAParallelPlane) {
  const ServoSystem sys = build_servo_system(scenario_for(FeatureSetKind::kRobust));
  expect_values(sys.s_star, vec({0, 0, kZstar / (2 * kL)}), "s*");
  for (const PlaneCase& pc : kPlanes) {
    const CrossImage c = nominal_image(pc.alpha, pc.beta, pc.gamma);
    expect_values(
        at_plane(sys, pc.alpha, pc.beta, pc.gamma).s,
        vec({-pc.alpha * kL / pc.gamma, -pc.beta * kL / pc.gamma, 2 / (c.x1 - c.x3 + c.y2 - c.y4)}),
        "robust");
  }
}

// ---- with errors --------------------------------------------------------------------------------

// A focal error alone, x~ = k x (docs/math.md section 7 item 3): the parallel plane at k Z* gives
// exactly s*. decoupled: 1/x~ = Z/(k L) per spot; with k_x != k_y its depth is
// Z (1/k_x + 1/k_y)/2. plane3d: the model laser triangulates depth Z_k / k at the same X, Y, so
// the fitted plane is (alpha, beta, gamma) / k.
TEST(FeatureValues, FocalErrorScalesTheDepthFeatures) {
  for (const double kx : {0.8, 1.25}) {
    for (const double ky : {kx, 1.1}) {
      for (FeatureSetKind f : {FeatureSetKind::kDecoupled, FeatureSetKind::kPlane3d,
                               FeatureSetKind::kRobust, FeatureSetKind::kAreaAngles}) {
        Scenario s = scenario_for(f);
        s.errors.fx_scale = kx, s.errors.fy_scale = ky;
        const ServoSystem sys = build_servo_system(s);
        const std::string what =
            std::string(to_string(f)) + " kx " + std::to_string(kx) + " ky " + std::to_string(ky);
        const double g = 0.7;
        Eigen::VectorXd expected;
        switch (f) {
          case FeatureSetKind::kDecoupled:
            expected = vec({0, 0, g * (1 / kx + 1 / ky) / 2});
            break;
          case FeatureSetKind::kRobust:  // |p1 - p3| = 2 kx L / Z, |p2 - p4| = 2 ky L / Z
            expected = vec({0, 0, g / ((kx + ky) * kL)});
            break;
          case FeatureSetKind::kAreaAngles:  // a = 2 kx ky L^2 / Z^2
            expected = vec({g / (kZstar * std::sqrt(kx * ky)), 0, 0});
            break;
          default:
            break;
        }
        if (f == FeatureSetKind::kPlane3d) {
          if (kx != ky) continue;  // the triangulated spots are then off one plane
          expected = vec({0.2 / kx, -0.15 / kx, g / kx});
          expect_values(at_plane(sys, 0.2, -0.15, g).s, expected, what);
        } else {
          expect_values(at_plane(sys, 0, 0, g).s, expected, what);
        }
        if (kx == ky)  // the parallel plane at k Z* cancels e
          expect_values(at_plane(sys, 0, 0, kx * kZstar).e, Eigen::VectorXd::Zero(3), what);
      }
    }
  }
}

// A principal-point error shifts every measured point by delta = du / fx (and dv / fy in y). On
// a parallel plane at Z, with a = L/Z:
//   decoupled  alpha = (1/(a + delta) + 1/(delta - a))/2 = -delta / (a^2 - delta^2),
//              gamma = (L/4)(2a / (a^2 - delta^2) + 2/a)   (delta along x only),
//   points_combination  (L/Z, delta_y, delta_x),  robust  (0, 0, Z / (2L)): the shift moves the
//   diagonals' intersection and both segments alike.
TEST(FeatureValues, PrincipalPointErrorShiftsThePoints) {
  const double du = 12.0, dv = -7.0, Z = 0.65, a = kL / Z, dx = du / 800, dy = dv / 800;
  {
    Scenario s = scenario_for(FeatureSetKind::kDecoupled);
    s.errors.u0_offset = du;
    const ServoSystem sys = build_servo_system(s);
    const double q = a * a - dx * dx;
    expect_values(at_plane(sys, 0, 0, Z).s, vec({-dx / q, 0, kL / 4 * (2 * a / q + 2 / a)}),
                  "decoupled");
  }
  for (FeatureSetKind f : {FeatureSetKind::kPointsCombination, FeatureSetKind::kRobust}) {
    Scenario s = scenario_for(f);
    s.errors.u0_offset = du, s.errors.v0_offset = dv;
    const ServoSystem sys = build_servo_system(s);
    expect_values(at_plane(sys, 0, 0, Z).s,
                  f == FeatureSetKind::kRobust ? vec({0, 0, Z / (2 * kL)}) : vec({a, dy, dx}),
                  to_string(f));
  }
}

// The cross rotated by phi about the camera y axis (sensor_rotation_deg = (0, phi, 0)), on the
// parallel plane Z: laser 1 starts at L (cos phi, 0, -sin phi) along (sin phi, 0, cos phi) and
// meets Z after mu1 = (Z + L sin phi) / cos phi, at X1 = L / cos phi + Z tan phi; lasers 2 and 4
// (in the rotation's axis) at X = Z tan phi, Y = +-L. So, with tau = tan phi, b = L / (Z cos phi):
//   points   x1 = b + tau, x3 = tau - b, x2 = x4 = tau, y2 = -y4 = L/Z;
//   decoupled alpha = tau / (tau^2 - b^2) (the bias of docs/math.md section 7 item 5);
//   robust    rho = 0, 1/d = 2 / (2b + 2L/Z) = Z cos phi / (L (1 + cos phi)).
TEST(FeatureValues, RotatedCrossOnAParallelPlane) {
  const double phi_deg = 2.0, phi = phi_deg * kDegToRad, Z = 0.65;
  const double tau = std::tan(phi), b = kL / (Z * std::cos(phi)), y = kL / Z;
  for (FeatureSetKind f : {FeatureSetKind::kPoints, FeatureSetKind::kDecoupled,
                           FeatureSetKind::kRobust, FeatureSetKind::kPointsCombination}) {
    Scenario s = scenario_for(f);
    s.errors.sensor_rotation_deg = Eigen::Vector3d(0, phi_deg, 0);
    const ServoSystem sys = build_servo_system(s);
    Eigen::VectorXd expected;
    switch (f) {
      case FeatureSetKind::kPoints:
        expected = vec({b + tau, 0, tau, y, tau - b, 0, tau, -y});
        break;
      case FeatureSetKind::kDecoupled:
        expected =
            vec({tau / (tau * tau - b * b), 0, kL / 4 * (1 / (b + tau) - 1 / (tau - b) + 2 / y)});
        break;
      case FeatureSetKind::kRobust:
        expected = vec({0, 0, Z * std::cos(phi) / (kL * (1 + std::cos(phi)))});
        break;
      default:  // points_combination
        expected = vec({(2 * b + 2 * y) / 4, 0, tau});
        break;
    }
    expect_values(at_plane(sys, 0, 0, Z).s, expected, to_string(f));
  }
}

// robust under any rigid misalignment of the (parallel) cross and any intrinsic error
// (fx_scale, fy_scale, u0, v0): on a parallel plane each spot is an affine function of its
// laser's origin (P_k = O_k + (Z - O_k,z)/u_z u), the camera and the measurement are affine too,
// and an affine map keeps the common midpoint of the segments p1p3 and p2p4 (origins O1 + O3 =
// O2 + O4): t = u = 1/2, rho = 0. Random cases; rho is a difference of O(1) terms, so the
// tolerance is absolute, 1e-12.
TEST(FeatureValues, RobustRhoVanishesUnderAnyRigidMisalignmentAndIntrinsics) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 30; ++i) {
    Scenario s = scenario_for(FeatureSetKind::kRobust);
    s.errors.sensor_rotation_deg = Eigen::Vector3d(3 * u(rng), 3 * u(rng), 10 * u(rng));
    s.errors.sensor_translation = Eigen::Vector3d(0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng));
    s.errors.fx_scale = 1 + 0.1 * u(rng), s.errors.fy_scale = 1 + 0.1 * u(rng);
    s.errors.u0_offset = 20 * u(rng), s.errors.v0_offset = 20 * u(rng);
    const ServoSystem sys = build_servo_system(s);
    const double Z = 0.6 + 0.15 * u(rng);
    const Evaluation ev = at_plane(sys, 0, 0, Z);
    EXPECT_NEAR(ev.s(0), 0.0, kRel) << "case " << i;
    EXPECT_NEAR(ev.s(1), 0.0, kRel) << "case " << i;
    // A translation of the cross alone leaves 1/d = Z / ((kx + ky) L).
    Scenario t = s;
    t.errors.sensor_rotation_deg.setZero();
    const ServoSystem sys_t = build_servo_system(t);
    expect_values(at_plane(sys_t, 0, 0, Z).s,
                  vec({0, 0, Z / ((s.errors.fx_scale + s.errors.fy_scale) * kL)}),
                  "robust, translation " + std::to_string(i));
  }
}

// Taught s* makes e = 0 at the desired plane for every set, whatever the errors.
TEST(FeatureValues, TaughtDesiredFeaturesCancelTheErrorAtTheDesiredPlane) {
  for (FeatureSetKind f :
       {FeatureSetKind::kPlane3d, FeatureSetKind::kPoints, FeatureSetKind::kPointsCombination,
        FeatureSetKind::kAreaAngles, FeatureSetKind::kDecoupled, FeatureSetKind::kRobust}) {
    Scenario s = scenario_for(f, DesiredSource::kTaught);
    s.errors.sensor_rotation_deg = Eigen::Vector3d(0.5, -0.3, 1.0);
    s.errors.sensor_translation = Eigen::Vector3d(0.004, -0.002, 0.001);
    s.errors.fx_scale = 1.07, s.errors.fy_scale = 0.95;
    s.errors.u0_offset = 6, s.errors.v0_offset = -4;
    const ServoSystem sys = build_servo_system(s);
    const Evaluation ev = at_plane(sys, 0, 0, kZstar);
    EXPECT_LT(ev.e.cwiseAbs().maxCoeff(), kRel) << to_string(f);
  }
}

}  // namespace
}  // namespace slvs
