// Property suite, one instantiation per (feature set, surface, truth) case, manif/Sophus style:
//  - the true interaction matrix L equals central finite differences of the measured s along
//    each screw direction, at 100+ random poses;
//  - ds/dx~ of every feature set equals forward-mode autodiff;
//  - in perfect conditions on a plane, the controller's current L_hat equals L.
// FD step h = 1e-6 on the screw: truncation ~ h^2 |s'''| and round-off ~ 1e-16 |s| / h, both
// below 1e-8 here; the tolerance 1e-6 * max(1, |L|_max) leaves two orders of margin and is
// still far below any formula error (O(|L|)).
#include <gtest/gtest.h>

#include "scenario_builders.hpp"

#include <unsupported/Eigen/AutoDiff>

namespace slvs {
namespace {

using testing::base_scenario;
using testing::surface_cases;

struct PropertyCase {
  FeatureSetKind features;
  std::string surface_name;
  SurfaceConfig surface;
  bool errors;
  bool explicit_sensor;
  PointCoordinates coordinates = PointCoordinates::kXY;
};

std::string case_name(const PropertyCase& c) {
  std::string n = std::string(to_string(c.features)) + "_" + c.surface_name +
                  (c.errors ? "_errors" : "_perfect") + (c.explicit_sensor ? "_explicit" : "");
  if (c.coordinates == PointCoordinates::kEpipolar) n += "_epipolar";
  return n;
}

std::vector<PropertyCase> all_cases() {
  std::vector<PropertyCase> cases;
  const FeatureSetKind laser_sets[] = {
      FeatureSetKind::kPlane3d,    FeatureSetKind::kPoints,    FeatureSetKind::kPointsCombination,
      FeatureSetKind::kAreaAngles, FeatureSetKind::kDecoupled, FeatureSetKind::kRobust};
  for (const auto& sc : surface_cases()) {
    for (bool errors : {false, true}) {
      for (FeatureSetKind f : laser_sets) cases.push_back({f, sc.name, sc.config, errors, false});
      cases.push_back({FeatureSetKind::kPoints, sc.name, sc.config, errors, false,
                       PointCoordinates::kEpipolar});
      cases.push_back({FeatureSetKind::kPlane3d, sc.name, sc.config, errors, true});
      cases.push_back({FeatureSetKind::kPoints, sc.name, sc.config, errors, true});
      cases.push_back({FeatureSetKind::kObjectPoints, sc.name, sc.config, errors, false});
    }
  }
  return cases;
}

class InteractionProperty : public ::testing::TestWithParam<PropertyCase> {
 protected:
  void SetUp() override {
    const PropertyCase& c = GetParam();
    scenario_ = base_scenario(c.features, c.surface);
    scenario_.task.point_coordinates = c.coordinates;
    if (c.explicit_sensor) scenario_.sensor = testing::explicit_five_lasers();
    std::mt19937 rng(12345);
    if (c.errors) {
      const std::size_t lasers =
          c.explicit_sensor ? scenario_.sensor.lasers.size() : std::size_t(4);
      testing::add_random_errors(scenario_, rng, lasers);
    }
    system_ = build_servo_system(scenario_);
    std::mt19937 pose_rng(777);
    poses_ = testing::random_poses(pose_rng, 120, [&](const Pose<double>& p) {
      // Keep a margin from the validity boundary so that +-h stays valid.
      const Evaluation ev = evaluate_pose(system_, p);
      return ev.valid && ev.validity_margin > 5.0;
    });
  }

  // The spots measured at camera pose `pose` (true sensor and camera, model camera).
  LaserMeasurement<double> measure_at(const Pose<double>& pose) const {
    return measure_spots(system_.true_sensor, system_.true_camera, system_.model_camera,
                         pulled_back(system_.surface_world, pose));
  }

  Scenario scenario_;
  ServoSystem system_;
  std::vector<Pose<double>> poses_;
};

TEST_P(InteractionProperty, TrueInteractionMatchesFiniteDifferences) {
  ASSERT_GE(poses_.size(), 100u) << "not enough valid random poses";
  const double h = 1e-6;
  for (const auto& pose : poses_) {
    const Evaluation ev = evaluate_pose(system_, pose);
    ASSERT_TRUE(ev.L.allFinite());
    Eigen::MatrixXd L_fd(ev.s.size(), 6);
    for (int j = 0; j < 6; ++j) {
      Vec6<double> xi = Vec6<double>::Zero();
      xi(j) = h;
      const Evaluation plus = evaluate_pose(system_, pose * se3_exp<double>(xi));
      const Evaluation minus = evaluate_pose(system_, pose * se3_exp<double>(Vec6<double>(-xi)));
      ASSERT_TRUE(plus.valid && minus.valid);
      L_fd.col(j) = (plus.s - minus.s) / (2 * h);
    }
    const double scale = std::max(1.0, ev.L.cwiseAbs().maxCoeff());
    ASSERT_LT((ev.L - L_fd).cwiseAbs().maxCoeff(), 1e-6 * scale) << "L =\n"
                                                                 << ev.L << "\nFD =\n"
                                                                 << L_fd;
  }
}

using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, 16, 1>>;

// Laser feature sets only (object points: s = x~, its Jacobian is the identity).
class FeatureJacobianProperty : public InteractionProperty {};

TEST_P(FeatureJacobianProperty, FeatureJacobianMatchesAutodiff) {
  ASSERT_GE(poses_.size(), 100u);
  for (const auto& pose : poses_) {
    const LaserMeasurement<double> m = measure_at(pose);
    const int n = int(m.measured.size());
    ASSERT_LE(2 * n, 16);
    ImagePoints<Dual> p;
    for (int k = 0; k < n; ++k)
      p.push_back(
          Vec2<Dual>(Dual(m.measured[k].x(), 16, 2 * k), Dual(m.measured[k].y(), 16, 2 * k + 1)));
    const VecX<Dual> s = feature_value<Dual>(system_.features, p);
    const Eigen::MatrixXd J = feature_jacobian<double>(system_.features, m.measured);
    ASSERT_EQ(J.rows(), s.size());
    for (int r = 0; r < s.size(); ++r) {
      // Same arithmetic up to evaluation order: round-off of the normal equations (plane3d).
      const double s_double = feature_value<double>(system_.features, m.measured)(r);
      EXPECT_NEAR(s(r).value(), s_double, 1e-12 * std::max(1.0, std::abs(s_double)));
      for (int c = 0; c < 2 * n; ++c)
        ASSERT_NEAR(J(r, c), s(r).derivatives()(c), 1e-9 * std::max(1.0, std::abs(J(r, c))))
            << "row " << r << " col " << c;
    }
  }
}

// Perfect conditions on a plane, laser feature sets.
class PerfectPlaneProperty : public InteractionProperty {};

TEST_P(PerfectPlaneProperty, ModelInteractionIsExact) {
  ASSERT_GE(poses_.size(), 100u);
  for (const auto& pose : poses_) {
    const LaserMeasurement<double> m = measure_at(pose);
    const MatX6<double> L_hat =
        model_interaction<double>(system_.features, system_.model_sensor, m.measured);
    const MatX6<double> L = evaluate_pose(system_, pose).L;
    ASSERT_LT((L - L_hat).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, L.cwiseAbs().maxCoeff()));
  }
}

std::vector<PropertyCase> cases_where(const std::function<bool(const PropertyCase&)>& keep) {
  std::vector<PropertyCase> out;
  for (const auto& c : all_cases())
    if (keep(c)) out.push_back(c);
  return out;
}

auto param_name = [](const auto& info) { return case_name(info.param); };

INSTANTIATE_TEST_SUITE_P(AllSetsAllSurfaces, InteractionProperty, ::testing::ValuesIn(all_cases()),
                         param_name);
INSTANTIATE_TEST_SUITE_P(LaserSets, FeatureJacobianProperty,
                         ::testing::ValuesIn(cases_where([](const PropertyCase& c) {
                           return c.features != FeatureSetKind::kObjectPoints;
                         })),
                         param_name);
INSTANTIATE_TEST_SUITE_P(LaserSetsOnPlane, PerfectPlaneProperty,
                         ::testing::ValuesIn(cases_where([](const PropertyCase& c) {
                           return c.features != FeatureSetKind::kObjectPoints && !c.errors &&
                                  c.surface_name == "plane";
                         })),
                         param_name);

// The spot-depth formula (tangent plane) against the exact ray parameter on each surface.
TEST(SpotDepthInteraction, MatchesRayParameterDerivative) {
  for (const auto& sc : surface_cases()) {
    const ServoSystem sys = build_servo_system(base_scenario(FeatureSetKind::kPoints, sc.config));
    std::mt19937 rng(4);
    const auto poses = testing::random_poses(rng, 100, [&](const Pose<double>& p) {
      const Evaluation ev = evaluate_pose(sys, p);
      return ev.valid && ev.validity_margin > 5.0;
    });
    ASSERT_GE(poses.size(), 100u) << sc.name;
    for (const auto& pose : poses) {
      for (std::size_t k = 0; k < sys.true_sensor.size(); ++k) {
        const Laser<double>& laser = sys.true_sensor[k];
        auto mu_at = [&](const Pose<double>& p) {
          return cast_spot(laser, pulled_back(sys.surface_world, p), sys.true_camera).mu;
        };
        const Spot<double> spot =
            cast_spot(laser, pulled_back(sys.surface_world, pose), sys.true_camera);
        const Row6<double> L = spot_depth_interaction(laser, spot.P, spot.normal);
        for (int j = 0; j < 6; ++j) {
          Vec6<double> xi = Vec6<double>::Zero();
          xi(j) = 1e-6;
          const double fd = (mu_at(pose * se3_exp<double>(xi)) -
                             mu_at(pose * se3_exp<double>(Vec6<double>(-xi)))) /
                            2e-6;
          ASSERT_NEAR(L(j), fd, 1e-6 * std::max(1.0, std::abs(L(j)))) << sc.name << " laser " << k;
        }
      }
    }
  }
}

}  // namespace
}  // namespace slvs
