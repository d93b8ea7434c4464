// Where the certifier's enclosures lose their width (issue 16, "measure before choosing"): over
// one small state box off x_d and parameter boxes of several centres and widths, the enclosures
// of f = dx/dt (ServoIntervalModel::evaluate) and of the parameter-only stage's G(p)
// (evaluate_stage) against the range of sampled values. Asserted: every sample lies inside its
// enclosure (soundness). Printed: the overestimation, sum of enclosure widths / sum of sampled
// ranges, for docs/certify.md section 8.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <utility>

#include <slvs/verify/certify_servo.hpp>
#include <slvs/verify/interval_servo.hpp>

#include "scenario_builders.hpp"

namespace slvs {
namespace {

struct ParameterBox {
  const char* name;
  double focal_lo, focal_hi, pp_lo, pp_hi;  // fx = fy scale; u0 = v0 offset, px
};

IntervalVector interval_box(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  IntervalVector b(lo.size());
  for (int i = 0; i < lo.size(); ++i) b(i) = Interval(lo(i), hi(i));
  return b;
}

// Sample k of a box of (x, p): x uniform; p at the 16 corners first, then uniform.
std::pair<Eigen::Vector3d, Eigen::Vector4d> sample(int k, const Eigen::Vector3d& x_lo,
                                                   const Eigen::Vector3d& x_hi,
                                                   const Eigen::Vector4d& p_lo,
                                                   const Eigen::Vector4d& p_hi,
                                                   std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::Vector3d x;
  Eigen::Vector4d p;
  for (int i = 0; i < 3; ++i) x(i) = x_lo(i) + u(rng) * (x_hi(i) - x_lo(i));
  for (int i = 0; i < 4; ++i)
    p(i) = p_lo(i) + (k < 16 ? (k >> i & 1) : u(rng)) * (p_hi(i) - p_lo(i));
  return {x, p};
}

TEST(EnclosureWidth, SamplesInsideAndOverestimationByParameterBox) {
  const ServoIntervalModel model(testing::decoupled_taught_scenario(),
                                 {ServoParameter::kFxScale, ServoParameter::kFyScale,
                                  ServoParameter::kU0Offset, ServoParameter::kV0Offset});
  const Eigen::Vector3d xd = model.desired_plane();
  // A state box of the probes' size (1/128 of the target level box), 0.03 rad off x_d.
  const Eigen::Vector3d x_lo = xd + Eigen::Vector3d(0.03, 0.03, -0.01),
                        x_hi = xd + Eigen::Vector3d(0.033, 0.033, -0.009);
  const ParameterBox boxes[] = {
      {"fx 1, pp [-1, 1]", 1.0, 1.0, -1.0, 1.0},
      {"fx 1, pp [-9.1, -8.9]", 1.0, 1.0, -9.1, -8.9},
      {"fx 1, pp [-10, -8]", 1.0, 1.0, -10.0, -8.0},
      {"fx [0.99, 1.01], pp [-1, 1]", 0.99, 1.01, -1.0, 1.0},
      {"fx [0.9, 0.92], pp [-1, 1]", 0.9, 0.92, -1.0, 1.0},
      {"fx [0.9, 0.92], pp [-10, -8]", 0.9, 0.92, -10.0, -8.0},
  };
  std::mt19937_64 rng(7);
  for (const ParameterBox& b : boxes) {
    const Eigen::Vector4d p_lo(b.focal_lo, b.focal_lo, b.pp_lo, b.pp_lo),
        p_hi(b.focal_hi, b.focal_hi, b.pp_hi, b.pp_hi);
    const ServoBox box = model.evaluate(interval_box(x_lo, x_hi), interval_box(p_lo, p_hi));
    const ServoStageBox stage = model.evaluate_stage(interval_box(p_lo, p_hi));
    ASSERT_TRUE(box.defined && stage.defined) << b.name;
    Eigen::Vector3d f_min = Eigen::Vector3d::Constant(1e300), f_max = -f_min;
    Eigen::MatrixXd g_min = Eigen::MatrixXd::Constant(stage.G.rows(), stage.G.cols(), 1e300),
                    g_max = -g_min;
    for (int k = 0; k < 400; ++k) {
      const auto [x, p] = sample(k, x_lo, x_hi, p_lo, p_hi, rng);
      const ServoPoint pt = model.evaluate(x, p);
      ASSERT_TRUE(pt.defined);
      for (int i = 0; i < 3; ++i) {
        EXPECT_TRUE(box.f(i).lower() <= pt.f(i) && pt.f(i) <= box.f(i).upper()) << b.name;
        f_min(i) = std::min(f_min(i), pt.f(i));
        f_max(i) = std::max(f_max(i), pt.f(i));
      }
      // G at p alone: the stage of a point box.
      const ServoStageBox g = model.evaluate_stage(interval_box(p, p));
      for (int i = 0; i < g.G.rows(); ++i)
        for (int j = 0; j < g.G.cols(); ++j) {
          const double v = 0.5 * (g.G(i, j).lower() + g.G(i, j).upper());
          EXPECT_TRUE(stage.G(i, j).lower() <= v && v <= stage.G(i, j).upper()) << b.name;
          g_min(i, j) = std::min(g_min(i, j), v);
          g_max(i, j) = std::max(g_max(i, j), v);
        }
    }
    double f_width = 0, f_range = 0, g_width = 0, g_range = 0;
    for (int i = 0; i < 3; ++i) f_width += box.f(i).width(), f_range += f_max(i) - f_min(i);
    for (int i = 0; i < stage.G.rows(); ++i)
      for (int j = 0; j < stage.G.cols(); ++j)
        g_width += stage.G(i, j).width(), g_range += g_max(i, j) - g_min(i, j);
    std::printf(
        "%-30s f: width %.3g / sampled %.3g = %6.2f   G: width %.3g / sampled %.3g = %6.2f\n",
        b.name, f_width, f_range, f_width / f_range, g_width, g_range,
        g_range > 0 ? g_width / g_range : 0.0);
  }
}

// dV/dt over small state boxes on the level set V = 0.03 (about half the falsification bound of
// the target box), in three directions from x_d, with the certifier's P for each parameter box:
// its enclosure's upper end against the largest sampled value. A sampled value >= 0 means V
// itself does not decrease there (the candidate, not the enclosure, is the limit).
TEST(EnclosureWidth, DecreaseOnTheLevelSetByParameterBox) {
  const std::vector<ServoParameter> keys = {ServoParameter::kFxScale, ServoParameter::kFyScale,
                                            ServoParameter::kU0Offset, ServoParameter::kV0Offset};
  const ServoIntervalModel model(testing::decoupled_taught_scenario(), keys);
  // A box the certifier proves to 99 % of its bound, and a corner cell of the target box that
  // it cuts into 4,096 parameter cells and proves to 0.6 % (measured with slvs certify,
  // --max-boxes 100000).
  const ParameterBox boxes[] = {
      {"fx [0.99, 1.01], pp [-1, 1]", 0.99, 1.01, -1.0, 1.0},
      {"fx [0.9, 0.92], pp [-10, -8]", 0.9, 0.92, -10.0, -8.0},
  };
  std::mt19937_64 rng(11);
  for (const ParameterBox& b : boxes) {
    const std::vector<ServoParameterRange> ranges = {{keys[0], b.focal_lo, b.focal_hi},
                                                     {keys[1], b.focal_lo, b.focal_hi},
                                                     {keys[2], b.pp_lo, b.pp_hi},
                                                     {keys[3], b.pp_lo, b.pp_hi}};
    ServoCertifyOptions opt;
    opt.certify.work_budget = 1;  // only the candidate is wanted
    const ServoCandidate cand =
        certify_servo(testing::decoupled_taught_scenario(), ranges, opt).candidate;
    ServoBoxOptions bo;
    bo.candidate = BoxCandidate::kQuadratic;
    bo.P = cand.P;
    bo.center = cand.center;
    const Eigen::Vector4d p_lo(b.focal_lo, b.focal_lo, b.pp_lo, b.pp_lo),
        p_hi(b.focal_hi, b.focal_hi, b.pp_hi, b.pp_hi);
    std::printf("%s\n", b.name);
    for (const int dir : {0, 4, 5}) {  // +alpha, +gamma, -gamma
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d(dir / 2) = dir % 2 ? -1.0 : 1.0;
      d *= std::sqrt(0.03 / d.dot(cand.P * d));
      const Eigen::Vector3d h = 0.01 * d.cwiseAbs().maxCoeff() * Eigen::Vector3d::Ones();
      const Eigen::Vector3d x_lo = cand.center + d - h, x_hi = cand.center + d + h;
      const ServoBox box = model.evaluate(interval_box(x_lo, x_hi), interval_box(p_lo, p_hi), bo);
      ASSERT_TRUE(box.defined) << b.name;
      double sampled_max = -1e300, sampled_min = 1e300;
      for (int k = 0; k < 200; ++k) {
        const auto [x, p] = sample(k, x_lo, x_hi, p_lo, p_hi, rng);
        const ServoPoint pt = model.evaluate(x, p);
        ASSERT_TRUE(pt.defined);
        const Eigen::Vector3d dx = x - cand.center;
        const double vdot = 2.0 * dx.dot(cand.P * pt.f);
        EXPECT_TRUE(box.Vdot.lower() <= vdot && vdot <= box.Vdot.upper()) << b.name;
        sampled_max = std::max(sampled_max, vdot);
        sampled_min = std::min(sampled_min, vdot);
      }
      std::printf(
          "  dir %d: dV/dt enclosure [%.3g, %.3g], sampled [%.3g, %.3g], width ratio %.2f\n", dir,
          box.Vdot.lower(), box.Vdot.upper(), sampled_min, sampled_max,
          box.Vdot.width() / (sampled_max - sampled_min));
    }
  }
}

}  // namespace
}  // namespace slvs
