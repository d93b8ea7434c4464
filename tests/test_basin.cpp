// Basins of attraction (analysis/basin.hpp, `slvs basin`): the start-pose parametrisation, the
// classification rules, the planar plant against the full pose, and the command's outputs.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <Eigen/Geometry>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <slvs/analysis/basin.hpp>
#include <slvs/scenario/scenario_toml.hpp>

#include "cli_fixture.hpp"

namespace {

namespace fs = std::filesystem;
using slvs::BasinOptions;
using slvs::BasinPoint;
using slvs::ParamRange;

slvs::Scenario default_scenario(const std::vector<std::string>& overrides = {}) {
  return slvs::parse_scenario(slvs::default_scenario_toml(), overrides, "default.toml");
}

// The default scenario with the points set, s* from the nominal model and a 0.5 deg sensor
// rotation: the 8-coordinate set cannot cancel e, the loop settles where L*^+ e = 0, e != 0.
const std::vector<std::string> kStallOverrides = {
    "task.features=\"points\"", "task.desired=\"model\"", "errors.sensor_rotation_deg[0]=0.5"};

ParamRange range(const std::string& key, double lo, double hi, int n) {
  return {key, lo, hi, n};
}

// ----------------------------------------------------------------------------- start poses

TEST(BasinStartPose, AxisThroughTheDesiredAxisPointAtTheGivenDepth) {
  const slvs::ServoSystem sys = slvs::build_servo_system(default_scenario());
  const Eigen::Vector3d P = slvs::desired_axis_point(sys);
  // The default desired pose faces the plane z = 0 at desired_depth.
  EXPECT_NEAR(P.z(), 0.0, 1e-12);
  EXPECT_NEAR((P - sys.desired_pose.p).norm(), sys.scenario.task.desired_depth, 1e-12);
  for (const auto& [tx, ty, d] : std::vector<std::tuple<double, double, double>>{
           {0, 0, 0.6}, {30, 0, 0.8}, {0, -45, 1.1}, {25, 40, 0.5}, {-60, 10, 0.9}}) {
    const slvs::Pose<double> start = slvs::basin_start_pose(sys, tx, ty, d);
    // Rotation: R* exp(tx e_x) exp(ty e_y).
    const Eigen::Matrix3d expected =
        sys.desired_pose.R *
        Eigen::AngleAxisd(tx * slvs::kDegToRad, Eigen::Vector3d::UnitX()).toRotationMatrix() *
        Eigen::AngleAxisd(ty * slvs::kDegToRad, Eigen::Vector3d::UnitY()).toRotationMatrix();
    EXPECT_LT((start.R - expected).norm(), 1e-14) << tx << " " << ty;
    // The optical axis passes through P at distance d.
    EXPECT_LT((start.p + d * start.R.col(2) - P).norm(), 1e-14);
    double tilt = 0.0, depth = 0.0;
    slvs::axis_tilt_and_depth(slvs::pulled_back(sys.surface_world, start), tilt, depth);
    EXPECT_NEAR(depth, d, 1e-12);
    const double expected_tilt =
        std::acos(std::cos(tx * slvs::kDegToRad) * std::cos(ty * slvs::kDegToRad)) /
        slvs::kDegToRad;
    EXPECT_NEAR(tilt, expected_tilt, 1e-9) << tx << " " << ty;
  }
}

// ----------------------------------------------------------------------------- classes

slvs::SimulationResult synthetic(slvs::StopReason reason, double error, double speed,
                                 double margin) {
  slvs::SimulationResult r;
  r.summary.reason = reason;
  r.summary.converged = reason == slvs::StopReason::kConverged;
  r.summary.final_error_norm = error;
  slvs::SimulationSample s;
  s.evaluation.valid = std::isfinite(speed);
  s.evaluation.v_applied = slvs::Vec6<double>::Zero();
  s.evaluation.v_applied(3) = std::isfinite(speed) ? speed : 0.0;
  s.evaluation.gain = 2.0;
  s.evaluation.validity_margin = margin;
  r.samples.push_back(s);
  return r;
}

TEST(BasinClass, Rules) {
  const slvs::ServoSystem sys = slvs::build_servo_system(default_scenario());
  const double tol = sys.scenario.simulation.tolerance;  // 1e-6
  BasinOptions o;                                        // stall_ratio 1e-3, boundary 1e-3
  double speed = 0.0;
  auto cls = [&](const slvs::SimulationResult& r) { return slvs::basin_class(sys, r, o, speed); };
  EXPECT_EQ(cls(synthetic(slvs::StopReason::kConverged, 0.9e-6, 1e-7, 5.0)),
            slvs::BasinClass::kConverged);
  EXPECT_EQ(cls(synthetic(slvs::StopReason::kSpotLost, 0.3, 0.1, 0.0)),
            slvs::BasinClass::kSpotLost);
  EXPECT_EQ(cls(synthetic(slvs::StopReason::kDiverged, 0.3, 0.1, 5.0)),
            slvs::BasinClass::kDiverged);
  EXPECT_EQ(cls(synthetic(slvs::StopReason::kLhatSingular, 0.3, 0.1, 5.0)),
            slvs::BasinClass::kDiverged);
  EXPECT_EQ(cls(synthetic(slvs::StopReason::kIntegrationFailure, 0.3, 0.1, 5.0)),
            slvs::BasinClass::kDiverged);
  // An integration failure with a spot on the image border is a spot loss.
  EXPECT_EQ(cls(synthetic(slvs::StopReason::kIntegrationFailure, 0.3, 0.1, 1e-7)),
            slvs::BasinClass::kSpotLost);
  // time_limit: stalled iff |v| <= 1e-3 * lambda * |e| (lambda = 2 here) and |e| > tol.
  EXPECT_EQ(cls(synthetic(slvs::StopReason::kTimeLimit, 0.01, 1.9e-5, 5.0)),
            slvs::BasinClass::kStalled);
  EXPECT_DOUBLE_EQ(speed, 1.9e-5);
  EXPECT_EQ(cls(synthetic(slvs::StopReason::kTimeLimit, 0.01, 2.1e-5, 5.0)),
            slvs::BasinClass::kTimeLimit);
  EXPECT_EQ(cls(synthetic(slvs::StopReason::kTimeLimit, 2 * tol, 1e-12, 5.0)),
            slvs::BasinClass::kStalled);
  EXPECT_EQ(cls(synthetic(slvs::StopReason::kTimeLimit, std::nan(""), 1e-3, 5.0)),
            slvs::BasinClass::kDiverged);
}

BasinPoint point_at(const slvs::BasinSetup& setup, const BasinOptions& o, double tx, double ty) {
  // The index of (tx, ty) on the setup's grid (single depth, no params).
  const ParamRange& rx = setup.axes[setup.axes.size() - 2];
  const ParamRange& ry = setup.axes.back();
  int kx = -1, ky = -1;
  for (int k = 0; k < rx.count; ++k)
    if (slvs::grid_value(rx, k) == tx) kx = k;
  for (int k = 0; k < ry.count; ++k)
    if (slvs::grid_value(ry, k) == ty) ky = k;
  EXPECT_GE(kx, 0);
  EXPECT_GE(ky, 0);
  return slvs::basin_point(setup, o, std::size_t(kx) * std::size_t(ry.count) + std::size_t(ky));
}

TEST(BasinPoint, ConvergedMatchesADirectSimulation) {
  BasinOptions o;
  o.tilt_x = range("tilt_x", -20, 20, 3);
  o.tilt_y = range("tilt_y", -20, 20, 3);
  const slvs::BasinSetup setup = slvs::prepare_basin(default_scenario(), o);
  EXPECT_EQ(setup.plant, slvs::PlantKind::kPlanar);
  // Default depth: along the initial axis, from (0.05, -0.03, -1) tilted by (20, -15, 0) deg
  // to the plane z = 0: 1 / (R e_z).z.
  const Eigen::Matrix3d R0 = slvs::so3_exp<double>(Eigen::Vector3d(20, -15, 0) * slvs::kDegToRad);
  EXPECT_NEAR(setup.initial_depth, 1.0 / R0(2, 2), 1e-12);
  const BasinPoint p = point_at(setup, o, 20, -20);
  EXPECT_EQ(p.cls, slvs::BasinClass::kConverged);
  EXPECT_EQ(p.reason, slvs::StopReason::kConverged);
  const slvs::SimulationResult direct =
      slvs::simulate(*setup.system, {slvs::PlantKind::kPlanar, false},
                     slvs::basin_start_pose(*setup.system, 20, -20, setup.initial_depth));
  EXPECT_EQ(p.t_final, direct.summary.t_final);  // bit for bit: same computation
  EXPECT_EQ(p.steps, direct.summary.steps);
  EXPECT_LT(p.final_error_norm, 1e-6);
  EXPECT_GT(p.t_final, 5.0);
  EXPECT_LT(p.t_final, 20.0);
}

TEST(BasinPoint, SpotLostAtTheStart) {
  BasinOptions o;
  o.tilt_x = range("tilt_x", 80, 80, 1);
  o.tilt_y = range("tilt_y", 80, 80, 1);
  const slvs::BasinSetup setup = slvs::prepare_basin(default_scenario(), o);
  const BasinPoint p = slvs::basin_point(setup, o, 0);
  EXPECT_EQ(p.cls, slvs::BasinClass::kSpotLost);
  EXPECT_EQ(p.t_final, 0.0);
  EXPECT_NE(p.detail.find("spot"), std::string::npos) << p.detail;
}

TEST(BasinPoint, StalledAtTheBiasEquilibrium) {
  BasinOptions o;
  o.tilt_x = range("tilt_x", -20, 20, 2);
  o.tilt_y = range("tilt_y", 10, 10, 1);
  const slvs::BasinSetup setup = slvs::prepare_basin(default_scenario(kStallOverrides), o);
  for (std::size_t i = 0; i < 2; ++i) {
    const BasinPoint p = slvs::basin_point(setup, o, i);
    EXPECT_EQ(p.cls, slvs::BasinClass::kStalled) << i;
    EXPECT_EQ(p.reason, slvs::StopReason::kTimeLimit);
    EXPECT_EQ(p.t_final, 20.0);
    // The error stays ~0.0124 while the command vanishes (lambda = 1).
    EXPECT_NEAR(p.final_error_norm, 0.01235, 1e-4);
    EXPECT_LT(p.final_speed, 1e-3 * p.final_error_norm);
    // Both starts end at the same biased equilibrium, ~17.4 deg from facing the plane.
    EXPECT_NEAR(p.final_tilt_deg, 17.3956, 1e-3);
  }
}

TEST(BasinPoint, StillMovingAtTheTimeLimit) {
  BasinOptions o;
  o.tilt_x = range("tilt_x", 30, 30, 1);
  o.tilt_y = range("tilt_y", 0, 0, 1);
  const slvs::BasinSetup setup = slvs::prepare_basin(default_scenario({"simulation.t_final=2"}), o);
  const BasinPoint p = slvs::basin_point(setup, o, 0);
  EXPECT_EQ(p.cls, slvs::BasinClass::kTimeLimit);
  EXPECT_GT(p.final_speed, 1e-3 * p.final_error_norm);
}

TEST(BasinPoint, InvalidParameterValueIsARow) {
  BasinOptions o;
  o.tilt_x = range("tilt_x", 0, 0, 1);
  o.tilt_y = range("tilt_y", 0, 0, 1);
  o.params = {range("controller.gain", -1, 1, 2)};
  const slvs::BasinSetup setup = slvs::prepare_basin(default_scenario(), o);
  const BasinPoint bad = slvs::basin_point(setup, o, 0);
  EXPECT_EQ(bad.cls, slvs::BasinClass::kInvalid);
  EXPECT_NE(bad.detail.find("controller.gain"), std::string::npos) << bad.detail;
  const BasinPoint good = slvs::basin_point(setup, o, 1);
  EXPECT_EQ(good.cls, slvs::BasinClass::kConverged);
  const std::string cells = slvs::basin_cells(bad);
  EXPECT_EQ(slvs::csv_split(cells).size() + 1, slvs::basin_columns(o).size()) << cells;
}

TEST(BasinSetup, BadOptions) {
  const slvs::Scenario base = default_scenario();
  auto fails = [&](BasinOptions o, const std::string& what) {
    try {
      (void)slvs::prepare_basin(base, o);
      ADD_FAILURE() << "no error for " << what;
    } catch (const slvs::AnalysisError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  BasinOptions o;
  o.depth = range("depth", -1, 1, 3);
  fails(o, "depth must be > 0");
  o = {};
  o.tilt_x = range("tilt_x", 1, 0, 3);
  fails(o, "LO <= HI");
  o = {};
  o.params = {range("controller.gian", 0, 1, 2)};
  fails(o, "not a numeric scenario key");
  o = {};
  o.params = {range("controller.gain", 0, 1, 2), range("controller.gain", 0, 1, 2)};
  fails(o, "given twice");
}

// ----------------------------------------------------------------------------- planar vs full

// The reduced planar model gives the same classes and times as the full pose: 7 x 7 starts over
// +-75 deg (converged starts, spots lost at the start and on the way), at tight integration
// tolerances (times within 1e-6 s; measured: 3e-8 s).
TEST(BasinPlant, PlanarAgreesWithFullPose) {
  BasinOptions o;
  o.tilt_x = range("tilt_x", -75, 75, 7);
  o.tilt_y = range("tilt_y", -75, 75, 7);
  const slvs::Scenario base = default_scenario(
      {"simulation.rtol=1e-12", "simulation.atol=1e-14", "simulation.tolerance=1e-4"});
  const slvs::BasinSetup planar = slvs::prepare_basin(base, o);
  BasinOptions full_options = o;
  full_options.full_pose = true;
  const slvs::BasinSetup full = slvs::prepare_basin(base, full_options);
  ASSERT_EQ(planar.plant, slvs::PlantKind::kPlanar);
  ASSERT_EQ(full.plant, slvs::PlantKind::kFullPose);
  std::map<std::string, int> classes;
  int lost_on_the_way = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < slvs::basin_size(planar); ++i) {
    const BasinPoint a = slvs::basin_point(planar, o, i);
    const BasinPoint b = slvs::basin_point(full, full_options, i);
    ++classes[to_string(a.cls)];
    if (a.cls == slvs::BasinClass::kSpotLost && a.t_final > 0) ++lost_on_the_way;
    EXPECT_EQ(a.cls, b.cls) << "start " << a.tilt_x_deg << ", " << a.tilt_y_deg;
    EXPECT_NEAR(a.t_final, b.t_final, 1e-6) << "start " << a.tilt_x_deg << ", " << a.tilt_y_deg;
    worst = std::max(worst, std::abs(a.t_final - b.t_final));
  }
  std::string seen;
  for (const auto& [c, n] : classes) seen += c + " " + std::to_string(n) + " ";
  std::cout << "classes: " << seen << " worst |t_planar - t_full| = " << worst << " s\n";
  EXPECT_GE(classes["converged"], 20) << seen;
  EXPECT_GE(classes["spot_lost"], 4) << seen;
  EXPECT_GE(lost_on_the_way, 4) << seen;
}

// ----------------------------------------------------------------------------- command line

using namespace slvs::testing;
const std::string& kDefaultScenario = default_scenario_path();

class BasinCli : public CliFixture {};

const std::string kScenarioArg = "--scenario " + sh_quote(kDefaultScenario);

TEST_F(BasinCli, OutputsWithADepthAxis) {
  const RunResult r = slvs("basin " + kScenarioArg +
                           " --grid tilt_x=-60:60:5 --grid tilt_y=-60:60:5 --grid depth=0.8:1.2:2"
                           " --threads 2 --out B");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = study_rows("B", "basin");
  ASSERT_EQ(rows.size(), 51u);
  EXPECT_EQ(rows[0],
            "index,tilt_x_deg,tilt_y_deg,depth,class,reason,detail,t_converged,t_final,"
            "final_error_norm,final_speed,final_tilt_deg,final_depth,steps");
  std::map<std::string, int> classes;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto cells = slvs::csv_split(rows[i]);
    ASSERT_EQ(cells.size(), 14u) << rows[i];
    const std::size_t index = i - 1;
    EXPECT_EQ(cells[0], std::to_string(index));
    // depth slowest, then tilt_x, tilt_y fastest.
    EXPECT_EQ(std::stod(cells[3]), index < 25 ? 0.8 : 1.2);
    EXPECT_EQ(std::stod(cells[1]), -60.0 + 30.0 * double((index / 5) % 5));
    EXPECT_EQ(std::stod(cells[2]), -60.0 + 30.0 * double(index % 5));
    ++classes[cells[4]];
    if (cells[4] == "converged") {
      EXPECT_EQ(cells[7], cells[8]);  // t_converged = t_final
      EXPECT_LT(std::stod(cells[9]), 1e-6);
    } else {
      EXPECT_EQ(cells[7], "");
    }
  }
  // The centre start converges at both depths.
  EXPECT_EQ(slvs::csv_split(rows[1 + 12])[4], "converged");
  EXPECT_EQ(slvs::csv_split(rows[1 + 37])[4], "converged");
  const nlohmann::json summary = read_json("B/summary.json");
  EXPECT_EQ(summary["plant"], "planar");
  EXPECT_EQ(summary["points"], 50);
  int total = 0;
  for (const auto& [c, n] : summary["counts"]["class"].items()) {
    total += n.get<int>();
    EXPECT_EQ(classes[c], n.get<int>()) << c;
  }
  EXPECT_EQ(total, 50);
  EXPECT_EQ(entries(), std::vector<std::string>{"B"});
}

TEST_F(BasinCli, ByteIdenticalForAnyThreadCountAndParamsAsAxes) {
  const std::string args = "basin " + kScenarioArg +
                           " --grid tilt_x=-40:40:4 --grid tilt_y=-40:40:3"
                           " --param controller.gain=-1:1.5:2 --no-plot --quiet";
  ASSERT_EQ(slvs(args + " --threads 1 --out T1").exit_code, 0);
  ASSERT_EQ(slvs(args + " --threads 2 --out T2").exit_code, 0);
  const std::string t1 = read_text(dir_ / "T1" / "basin.csv");
  EXPECT_EQ(t1, read_text(dir_ / "T2" / "basin.csv"));
  const auto rows = lines(t1);
  ASSERT_EQ(rows.size(), 25u);
  EXPECT_NE(rows[0].find(",depth,controller.gain,class,"), std::string::npos) << rows[0];
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto cells = slvs::csv_split(rows[i]);
    // The first 12 starts have gain -1: an invalid scenario.
    EXPECT_EQ(cells[5], i <= 12 ? "invalid" : "converged") << rows[i];
  }
}

TEST_F(BasinCli, FullPoseFlag) {
  const RunResult r =
      slvs("basin " + kScenarioArg +
           " --grid tilt_x=0:30:2 --grid tilt_y=0:0:1 --full-pose --no-plot --out F");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("full_pose plant"), std::string::npos) << r.out;
  const nlohmann::json summary = read_json("F/summary.json");
  EXPECT_EQ(summary["plant"], "full_pose");
  EXPECT_EQ(summary["counts"]["class"]["converged"], 2);
}

TEST_F(BasinCli, BadInputFailsCleanly) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--grid foo=1:2:3", "unknown axis 'foo'"},
      {"--grid tilt_x=1:2", "missing the number of values"},
      {"--grid tilt_x=2:1:3", "LO > HI"},
      {"--grid tilt_x=0:1:3 --grid tilt_x=0:1:3", "given twice"},
      {"--grid depth=-1:1:3", "depth must be > 0"},
      {"--grid tilt_y=0:1:0", "N must be >= 1"},
      {"--param controller.gian=0:1:2", "not a numeric scenario key"},
      {"--set task.desired_depth=0.05", "desired pose: spot 1 outside_image"},
  };
  expect_each_fails_cleanly("basin " + kScenarioArg, cases);
}

}  // namespace
