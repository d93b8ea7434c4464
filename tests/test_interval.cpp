// Interval arithmetic (verify/interval.hpp) and the interval evaluation of the planar closed loop
// (verify/interval_servo.hpp): outward rounding, the rigorous atan, and containment of the
// simulator's double dx/dt (servo/closed_loop.hpp, planar_closed_loop_rate<double>) at random
// points, for every laser feature set, every interaction choice and both sources of s*; the
// autodiff Jacobians against central differences.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/servo/closed_loop.hpp>
#include <slvs/verify/interval.hpp>
#include <slvs/verify/interval_servo.hpp>

namespace slvs {
namespace {

TEST(Interval, OutwardRoundingEnclosesTheExactResults) {
  const Interval third = Interval(1.0) / Interval(3.0);
  EXPECT_LT(third.lower(), third.upper());
  EXPECT_EQ(std::nextafter(third.lower(), 1.0), third.upper());  // one ulp wide
  // 0.1 + 0.2 (as doubles) = 0.3000000000000000166533453693773481063544750213623046875 exactly.
  const Interval s = Interval(0.1) + Interval(0.2);
  EXPECT_LE(s.lower(), 0.30000000000000001665);
  EXPECT_GE(s.upper(), 0.30000000000000001665);
  EXPECT_LT(s.lower(), s.upper());
  const Interval r = sqrt(Interval(2.0));
  EXPECT_LT(r.lower() * r.lower(), 2.0 + 1e-15);
  EXPECT_LT(r.lower(), r.upper());
  EXPECT_LE(square(Interval(-1.0, 2.0)).lower(), 0.0);
  EXPECT_EQ(square(Interval(-1.0, 2.0)).lower(), 0.0);
  EXPECT_EQ(square(Interval(-1.0, 2.0)).upper(), 4.0);
  EXPECT_EQ(pow(Interval(-2.0, 1.0), 3).lower(), -8.0);
  EXPECT_EQ(pow(Interval(-2.0, 1.0), 2).lower(), 0.0);
  // The rounding mode is restored.
  EXPECT_EQ(std::fegetround(), FE_TONEAREST);
  EXPECT_EQ(0.1 + 0.2, 0.30000000000000004);
}

TEST(Interval, UndefinedOperationsAreFlaggedNotNarrowed) {
  clear_interval_undefined();
  const Interval q = Interval(1.0) / Interval(-1.0, 1.0);
  EXPECT_TRUE(interval_undefined());
  EXPECT_FALSE(q.is_finite());
  clear_interval_undefined();
  (void)(Interval(1.0) / Interval(1.0, 2.0));
  EXPECT_FALSE(interval_undefined());
  EXPECT_THROW(Interval(2.0, 1.0), std::invalid_argument);
}

TEST(Interval, RigorousAtanEnclosesStdAtan) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-30.0, 30.0);
  for (int i = 0; i < 2000; ++i) {
    const double x = i < 1000 ? u(rng) : u(rng) / 100.0;
    const Interval a = rigorous_atan(Interval(x));
    // std::atan is within 1 ulp: the enclosure must hold it or its neighbour, and be tight.
    EXPECT_LE(a.lower(), std::nextafter(std::atan(x), 10.0)) << x;
    EXPECT_GE(a.upper(), std::nextafter(std::atan(x), -10.0)) << x;
    EXPECT_LT(a.upper() - a.lower(), 1e-14) << x;
  }
  const Interval w = rigorous_atan(Interval(-0.5, 2.0));
  EXPECT_LE(w.lower(), std::atan(-0.5));
  EXPECT_GE(w.upper(), std::atan(2.0));
  // atan(1) = pi/4.
  const Interval one = rigorous_atan(Interval(1.0));
  EXPECT_TRUE(one.contains(0.78539816339744830962));
}

// ---- the servo loop --------------------------------------------------------------------------

Scenario servo_scenario(FeatureSetKind set, DesiredSource desired, InteractionChoice interaction) {
  Scenario s;
  s.task.features = set;
  s.task.desired = desired;
  s.task.initial_position = Eigen::Vector3d(0.0, 0.0, -0.7);
  s.controller.interaction = interaction;
  s.controller.gain = 0.8;
  s.errors.fx_scale = 1.05;
  s.errors.fy_scale = 0.97;
  s.errors.u0_offset = 4.0;
  s.errors.v0_offset = -3.0;
  s.errors.hand_eye_rotation_deg = Eigen::Vector3d(1.0, -2.0, 0.5);
  s.errors.sensor_rotation_deg = Eigen::Vector3d(0.3, -0.2, 0.1);
  s.errors.sensor_translation = Eigen::Vector3d(0.002, -0.001, 0.0);
  return s;
}

const std::vector<ServoParameter> kAllIntrinsics = {
    ServoParameter::kFxScale, ServoParameter::kFyScale, ServoParameter::kU0Offset,
    ServoParameter::kV0Offset};

struct SetCase {
  FeatureSetKind set;
  PointCoordinates coordinates = PointCoordinates::kXY;
};

std::vector<SetCase> set_cases() {
  return {{FeatureSetKind::kDecoupled},
          {FeatureSetKind::kRobust},
          {FeatureSetKind::kPlane3d},
          {FeatureSetKind::kPointsCombination},
          {FeatureSetKind::kAreaAngles},
          {FeatureSetKind::kPoints},
          {FeatureSetKind::kPoints, PointCoordinates::kEpipolar}};
}

Eigen::Vector3d random_plane(std::mt19937& rng) {
  std::uniform_real_distribution<double> tilt(-0.25, 0.25), depth(0.45, 0.8);
  return Eigen::Vector3d(tilt(rng), tilt(rng), depth(rng));
}

// The interval enclosure of dx/dt over a small box around x, at the scenario's own parameters,
// holds the simulator's value; the point evaluation agrees with it to rounding.
TEST(IntervalServo, EnclosesTheSimulatorsRateForEverySetAndChoice) {
  std::mt19937 rng(11);
  int checked = 0;
  for (const SetCase& sc : set_cases()) {
    for (DesiredSource desired : {DesiredSource::kTaught, DesiredSource::kModel}) {
      for (InteractionChoice ic :
           {InteractionChoice::kDesired, InteractionChoice::kCurrent, InteractionChoice::kMean}) {
        Scenario s = servo_scenario(sc.set, desired, ic);
        s.task.point_coordinates = sc.coordinates;
        const ServoIntervalModel model(s, kAllIntrinsics);
        const ServoSystem& sys = model.system();
        const Eigen::VectorXd p = model.nominal_parameters();
        for (int trial = 0; trial < 25; ++trial) {
          const Eigen::Vector3d x = random_plane(rng);
          if (!evaluate_plane(sys, {x(0), x(1), x(2)}).valid) continue;
          const Eigen::Vector3d f_sim = planar_closed_loop_rate<double>(sys, x);
          const ServoPoint pt = model.evaluate(x, p);
          ASSERT_TRUE(pt.defined);
          EXPECT_GT(pt.margin, 0.0);
          const double scale = std::max(1e-3, f_sim.norm());
          EXPECT_LT((pt.f - f_sim).norm(), 1e-12 * scale)
              << to_string(sc.set) << " " << trial << "\n"
              << pt.f.transpose() << "\n"
              << f_sim.transpose();
          // A box of relative half-width 1e-9 in every state and parameter.
          IntervalVector X(3), P(p.size());
          for (int i = 0; i < 3; ++i) {
            const double h = 1e-9 * std::max(1.0, std::abs(x(i)));
            X(i) = Interval(x(i) - h, x(i) + h);
          }
          for (int j = 0; j < p.size(); ++j) {
            const double h = 1e-9 * std::max(1.0, std::abs(p(j)));
            P(j) = Interval(p(j) - h, p(j) + h);
          }
          const ServoBox box = model.evaluate(X, P);
          ASSERT_TRUE(box.defined) << to_string(sc.set);
          EXPECT_TRUE(box.valid);
          for (int i = 0; i < 3; ++i)
            EXPECT_TRUE(box.f(i).contains(f_sim(i)))
                << to_string(sc.set) << " " << to_string(desired) << " " << to_string(ic) << " "
                << i << ": " << box.f(i) << " vs " << f_sim(i);
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 600);
}

// Point boxes (degenerate intervals): the enclosure is a few ulps wide and holds the simulator's
// value up to the simulator's own rounding.
TEST(IntervalServo, PointBoxesAreTight) {
  const Scenario s = servo_scenario(FeatureSetKind::kDecoupled, DesiredSource::kTaught,
                                    InteractionChoice::kDesired);
  const ServoIntervalModel model(s, kAllIntrinsics);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d x = random_plane(rng);
    const Eigen::Vector3d f_sim = planar_closed_loop_rate<double>(model.system(), x);
    IntervalVector X(3), P(4);
    for (int i = 0; i < 3; ++i) X(i) = Interval(x(i));
    const Eigen::VectorXd p = model.nominal_parameters();
    for (int j = 0; j < 4; ++j) P(j) = Interval(p(j));
    const ServoBox box = model.evaluate(X, P);
    ASSERT_TRUE(box.defined);
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT(box.f(i).width(), 1e-12 * std::max(1.0, std::abs(f_sim(i))));
      const double slack = 1e-13 * std::max(1e-3, f_sim.norm());
      EXPECT_LE(box.f(i).lower(), f_sim(i) + slack);
      EXPECT_GE(box.f(i).upper(), f_sim(i) - slack);
    }
  }
}

// Boxes of growing size around random points: every sampled (x, p) inside has its double f,
// e and validity inside the enclosures.
TEST(IntervalServo, WideBoxesHoldEverySample) {
  std::mt19937 rng(17);
  for (const SetCase& sc : set_cases()) {
    Scenario s = servo_scenario(sc.set, DesiredSource::kTaught, InteractionChoice::kCurrent);
    s.task.point_coordinates = sc.coordinates;
    const ServoIntervalModel model(s, kAllIntrinsics);
    const Eigen::VectorXd p0 = model.nominal_parameters();
    for (int trial = 0; trial < 12; ++trial) {
      const Eigen::Vector3d x0 = random_plane(rng);
      const double r = 1e-3 * std::pow(10.0, trial % 3);
      IntervalVector X(3), P(4);
      for (int i = 0; i < 3; ++i) X(i) = Interval(x0(i) - r, x0(i) + r);
      const Eigen::Vector4d pw(0.05, 0.05, 5.0, 5.0);
      for (int j = 0; j < 4; ++j) P(j) = Interval(p0(j) - pw(j) * r * 100, p0(j) + pw(j) * r * 100);
      const ServoBox box = model.evaluate(X, P);
      if (!box.defined) continue;
      std::uniform_real_distribution<double> u(0.0, 1.0);
      for (int k = 0; k < 30; ++k) {
        Eigen::Vector3d x;
        Eigen::VectorXd p(4);
        for (int i = 0; i < 3; ++i) x(i) = X(i).lower() + u(rng) * (X(i).upper() - X(i).lower());
        for (int j = 0; j < 4; ++j) p(j) = P(j).lower() + u(rng) * (P(j).upper() - P(j).lower());
        const ServoPoint pt = model.evaluate(x, p);
        ASSERT_TRUE(pt.defined);
        for (int i = 0; i < 3; ++i) EXPECT_TRUE(box.f(i).contains(pt.f(i))) << to_string(sc.set);
        for (int i = 0; i < pt.e.size(); ++i)
          EXPECT_TRUE(box.e(i).contains(pt.e(i))) << to_string(sc.set);
        if (box.valid) {
          EXPECT_GT(pt.margin, 0.0);
        }
      }
    }
  }
}

// Autodiff Jacobians (double and interval) against central differences.
TEST(IntervalServo, JacobiansMatchFiniteDifferences) {
  std::mt19937 rng(23);
  for (const SetCase& sc : set_cases()) {
    for (InteractionChoice ic : {InteractionChoice::kDesired, InteractionChoice::kCurrent}) {
      Scenario s = servo_scenario(sc.set, DesiredSource::kTaught, ic);
      s.task.point_coordinates = sc.coordinates;
      std::vector<ServoParameter> params = kAllIntrinsics;
      params.push_back(ServoParameter::kGain);
      const ServoIntervalModel model(s, params);
      const Eigen::VectorXd p = model.nominal_parameters();
      for (int trial = 0; trial < 5; ++trial) {
        const Eigen::Vector3d x = random_plane(rng);
        const ServoPoint pt = model.evaluate(x, p, true);
        ASSERT_EQ(pt.jac_f.cols(), 8);
        Eigen::MatrixXd fd(3, 8), fde(pt.e.size(), 8);
        for (int k = 0; k < 8; ++k) {
          Eigen::Vector3d xp = x, xm = x;
          Eigen::VectorXd pp = p, pm = p;
          const double h = k < 3 ? 1e-6 : 1e-6 * std::max(1.0, std::abs(p(k - 3)));
          if (k < 3)
            xp(k) += h, xm(k) -= h;
          else
            pp(k - 3) += h, pm(k - 3) -= h;
          const ServoPoint a = model.evaluate(xp, pp), b = model.evaluate(xm, pm);
          fd.col(k) = (a.f - b.f) / (2 * h);
          fde.col(k) = (a.e - b.e) / (2 * h);
        }
        EXPECT_LT((fd - pt.jac_f).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.norm()))
            << to_string(sc.set) << "\n"
            << fd << "\n\n"
            << pt.jac_f;
        EXPECT_LT((fde - pt.jac_e).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fde.norm()));
        // The interval Jacobian d f / dx over a small box holds the double one at its centre.
        IntervalVector X(3), P(5);
        for (int i = 0; i < 3; ++i) X(i) = Interval(x(i) - 1e-7, x(i) + 1e-7);
        for (int j = 0; j < 5; ++j) P(j) = Interval(p(j) - 1e-7, p(j) + 1e-7);
        ServoBoxOptions o;
        o.jacobian = true;
        const ServoBox box = model.evaluate(X, P, o);
        ASSERT_TRUE(box.defined);
        for (int i = 0; i < 3; ++i)
          for (int k = 0; k < 3; ++k)
            EXPECT_TRUE(box.jac_x(i, k).contains(pt.jac_f(i, k)))
                << to_string(sc.set) << " " << i << "," << k << ": " << box.jac_x(i, k) << " vs "
                << pt.jac_f(i, k);
        for (int i = 0; i < pt.e.size(); ++i)
          for (int k = 0; k < 3; ++k) EXPECT_TRUE(box.jac_e_x(i, k).contains(pt.jac_e(i, k)));
      }
    }
  }
}

// With s* taught, x_d is an equilibrium for every parameter.
TEST(IntervalServo, TaughtDesiredPlaneIsAnEquilibriumForEveryParameter) {
  const Scenario s =
      servo_scenario(FeatureSetKind::kRobust, DesiredSource::kTaught, InteractionChoice::kCurrent);
  const ServoIntervalModel model(s, kAllIntrinsics);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector4d p(1.0 + 0.1 * u(rng), 1.0 + 0.1 * u(rng), 10 * u(rng), 10 * u(rng));
    const ServoPoint pt = model.evaluate(model.desired_plane(), p);
    EXPECT_LT(pt.f.norm(), 1e-14);
    EXPECT_LT(pt.e.norm(), 1e-14);
  }
}

// The parameter-only stage (taught s*(p), L*(p)) over parameter boxes holds the system built at
// every sampled p (build_servo_system: the simulator's own s* and L*), at both Taylor orders.
TEST(IntervalServo, StageEnclosuresHoldTheSystemsTaughtReferences) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const SetCase& sc : set_cases()) {
    Scenario s = servo_scenario(sc.set, DesiredSource::kTaught, InteractionChoice::kDesired);
    s.task.point_coordinates = sc.coordinates;
    ServoIntervalModel model(s, kAllIntrinsics);
    const Eigen::VectorXd p0 = model.nominal_parameters();
    for (int order = 1; order <= 2; ++order) {
      model.set_stage_order(order);
      int defined = 0;
      for (const double r : {0.002, 0.01}) {
        IntervalVector P(4);
        const Eigen::Vector4d pw(1.0, 1.0, 100.0, 100.0);  // r = 0.01: +-1 %, +-1 px
        for (int j = 0; j < 4; ++j) P(j) = Interval(p0(j) - pw(j) * r, p0(j) + pw(j) * r);
        const ServoStageBox box = model.evaluate_stage(P);
        if (!box.defined) continue;
        ++defined;
        for (int k = 0; k < 10; ++k) {
          Eigen::VectorXd p(4);
          for (int j = 0; j < 4; ++j) p(j) = P(j).lower() + u(rng) * (P(j).upper() - P(j).lower());
          const ServoSystem sys = build_servo_system(model.scenario_with(p));
          for (int i = 0; i < sys.s_star.size(); ++i)
            EXPECT_TRUE(box.s_star(i).contains(sys.s_star(i))) << to_string(sc.set) << " " << i;
          for (int i = 0; i < sys.L_star.rows(); ++i)
            for (int j = 0; j < 6; ++j)
              EXPECT_TRUE(box.L_star(i, j).contains(sys.L_star(i, j)))
                  << to_string(sc.set) << " order " << order << " (" << i << ", " << j << ")";
        }
      }
      EXPECT_GT(defined, 0) << to_string(sc.set) << " order " << order;
    }
  }
}

// The stage's models on the decoupled set. At +-1 %, +-1 px the widths of G(p) = -lambda
// L*(p)^+ summed are 1.95 with one first-order model and 0.137 with the default (midpoint value
// and derivatives, second-order models on 2^4 sub-boxes for the rest); the sampled range sums
// to 0.120. At +-5 %, +-5 px the default stays defined where a first-order model loses a pivot
// already at +-2 %, and 3^4 sub-boxes are tighter than 2^4 (widths 2.6 and 14.4).
TEST(IntervalServo, SecondOrderStageIsTighter) {
  Scenario s;
  s.task.features = FeatureSetKind::kDecoupled;
  s.task.desired = DesiredSource::kTaught;
  s.controller.interaction = InteractionChoice::kDesired;
  s.task.initial_position = Eigen::Vector3d(0.0, 0.0, -0.7);
  ServoIntervalModel model(s, kAllIntrinsics);
  auto box_of = [](double focal, double px) {
    IntervalVector P(4);
    P << Interval(1 - focal, 1 + focal), Interval(1 - focal, 1 + focal), Interval(-px, px),
        Interval(-px, px);
    return P;
  };
  auto total_width = [](const IntervalMatrix& G) {
    double w = 0;
    for (int i = 0; i < G.rows(); ++i)
      for (int j = 0; j < G.cols(); ++j) w += G(i, j).upper() - G(i, j).lower();
    return w;
  };
  // The sampled range of G at +-1 %, +-1 px (corners and random points).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd lo, hi;
  for (int k = 0; k < 300; ++k) {
    IntervalVector p(4);
    p << Interval(1 + 0.01 * u(rng)), Interval(1 + 0.01 * u(rng)), Interval(u(rng)),
        Interval(u(rng));
    const ServoStageBox b = model.evaluate_stage(p);
    const Eigen::MatrixXd g = b.G.unaryExpr([](const Interval& i) { return i.lower(); });
    lo = k == 0 ? g : Eigen::MatrixXd(lo.cwiseMin(g));
    hi = k == 0 ? g : Eigen::MatrixXd(hi.cwiseMax(g));
  }
  const double sampled = (hi - lo).sum();
  model.set_stage_order(1);
  const ServoStageBox first = model.evaluate_stage(box_of(0.01, 1.0));
  const ServoStageBox first_wide = model.evaluate_stage(box_of(0.02, 2.0));
  model.set_stage_order(2);
  const ServoStageBox second = model.evaluate_stage(box_of(0.01, 1.0));
  const ServoStageBox second_wide = model.evaluate_stage(box_of(0.05, 5.0));
  model.set_stage_order(2, 3);
  const ServoStageBox third_wide = model.evaluate_stage(box_of(0.05, 5.0));
  ASSERT_TRUE(first.defined);
  ASSERT_TRUE(second.defined);
  EXPECT_GT(total_width(second.G), sampled);  // an enclosure
  EXPECT_LT(total_width(second.G), 1.3 * sampled);
  EXPECT_LT(total_width(second.G), 0.1 * total_width(first.G));
  EXPECT_FALSE(first_wide.defined);
  ASSERT_TRUE(second_wide.defined);
  ASSERT_TRUE(third_wide.defined);
  EXPECT_LT(total_width(third_wide.G), 0.25 * total_width(second_wide.G));
}

TEST(IntervalServo, RefusesWhatItCannotEnclose) {
  Scenario s = servo_scenario(FeatureSetKind::kDecoupled, DesiredSource::kTaught,
                              InteractionChoice::kDesired);
  auto message = [&](const Scenario& bad) {
    try {
      ServoIntervalModel model(bad, kAllIntrinsics);
    } catch (const ServoError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  Scenario d = s;
  d.camera.k1 = 0.01;
  EXPECT_EQ(message(d).rfind("camera.k1:", 0), 0u) << message(d);
  Scenario g = s;
  g.controller.gain_at_zero = 2.0;
  EXPECT_EQ(message(g).rfind("controller.gain_at_zero:", 0), 0u);
  Scenario v = s;
  v.controller.max_angular_speed = 0.5;
  EXPECT_EQ(message(v).rfind("controller.max_angular_speed:", 0), 0u);
  Scenario sp = s;
  sp.surface.type = SurfaceType::kSphere;
  sp.surface.center = Eigen::Vector3d(0, 0, 1.5);
  sp.surface.radius = 1.5;
  EXPECT_EQ(message(sp).rfind("surface.type:", 0), 0u);
}

}  // namespace
}  // namespace slvs
