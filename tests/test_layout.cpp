// Laser layout design (analysis/layout.hpp, apps/cmd_optimise.cpp, docs/layout.md): closed forms
// of the terms on the nominal cross, the parametrisation, the search (feasible, at least as good
// as the cross, reproducible, consistent across seeds), the CLI outputs (layout.toml re-evaluates
// to the report's numbers; simulate and sweep run on it) and its errors.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include <slvs/analysis/layout.hpp>
#include <slvs/analysis/stability.hpp>
#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/servo/simulate.hpp>

#include "cli_fixture.hpp"

namespace slvs {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kDefaultScenario = std::string(SLVS_SOURCE_DIR) + "/scenarios/default.toml";

// The default scenario with the CLI's default settings (Zmin = 0.7 Z*, Zmax = 1.5 Z*).
LayoutProblem default_problem(std::vector<WeightedObjective> objectives, int lasers = 4) {
  LayoutProblem p;
  p.scenario = load_scenario_file(kDefaultScenario);
  p.features = FeatureSetKind::kPoints;
  p.objectives = std::move(objectives);
  p.lasers = lasers;
  p.min_depth = 0.7 * p.scenario.task.desired_depth;
  p.max_depth = 1.5 * p.scenario.task.desired_depth;
  return p;
}

LayoutSearchOptions quiet_search(unsigned long seed = 1) {
  LayoutSearchOptions o;
  o.starts = 2;
  o.global_evaluations = 1500;
  o.local_evaluations = 1000;
  o.seed = seed;
  return o;
}

double rel(double a, double b) {
  return std::abs(a - b) / std::max({std::abs(a), std::abs(b), 1e-300});
}

// ---------------------------------------------------------------------------------------------
// Closed forms on the nominal cross (points features, parallel lasers at L = 0.1 m, Z* = 0.6 m,
// f = 800 px). Only x1, y2, x3, y4 move: their rows of L* on (Vz, Wx, Wy) are
// (L/Z^2) (1, 0, -L), (1, L, 0), (-1, 0, -L), (-1, L, 0), so L*'L* = (L/Z^2)^2 diag(4, 2L^2, 2L^2):
//   sigma_3 / sigma_1 = sqrt(2) L / 2, orthogonal columns (decoupling 0), and with pixel noise
//   s on every coordinate (sigma_n = s / f) Cov = sigma_n^2 (L*'L*)^-1:
//   tilt std = sigma_n Z^2 / L^2 (rad), depth std = sigma_n Z^2 / (2 L),
//   noise = 1000 sigma_n Z^2 / L^2 sqrt(1 + L^2 / (4 Z^2)).
TEST(Layout, NominalCrossTermsMatchTheClosedForms) {
  const LayoutProblem p = default_problem({{LayoutObjective::kConditioning, 1.0}});
  const LayoutEvaluator ev(p);
  const LayoutEvaluation e = ev.evaluate(ev.nominal_cross(), true);
  const double L = 0.1, Z = 0.6, sn = 0.5 / 800.0;
  EXPECT_NEAR(e.conditioning, std::sqrt(2.0) * L / 2, 1e-12);
  EXPECT_NEAR(e.terms[int(LayoutObjective::kConditioning)], 1 - std::sqrt(2.0) * L / 2, 1e-12);
  EXPECT_NEAR(e.terms[int(LayoutObjective::kDecoupling)], 0.0, 1e-12);
  EXPECT_NEAR(e.noise_tilt_std_deg, sn * Z * Z / (L * L) / kDegToRad, 1e-10);
  EXPECT_NEAR(e.noise_depth_std_mm, 1000 * sn * Z * Z / (2 * L), 1e-10);
  EXPECT_NEAR(e.terms[int(LayoutObjective::kNoise)],
              1000 * sn * Z * Z / (L * L) * std::sqrt(1 + L * L / (4 * Z * Z)), 1e-9);
  EXPECT_TRUE(e.feasible);
  // plane3d: L* = L_abg at the goal, a signed permutation: conditioning 1, decoupling 0, and the
  // same plane covariance (the least-squares plane of four points).
  LayoutProblem q = p;
  q.features = FeatureSetKind::kPlane3d;
  const LayoutEvaluation f = LayoutEvaluator(q).evaluate(ev.nominal_cross(), true);
  EXPECT_NEAR(f.conditioning, 1.0, 1e-12);
  EXPECT_NEAR(f.terms[int(LayoutObjective::kDecoupling)], 0.0, 1e-12);
  EXPECT_NEAR(f.terms[int(LayoutObjective::kNoise)], e.terms[int(LayoutObjective::kNoise)], 1e-9);
}

// convergence on the cross with plane3d features and L*: in perfect conditions s = (alpha, beta,
// gamma) exactly, as the decoupled set, so docs/math.md 7.1 gives the trajectory in closed form:
// sin(theta(t)) = sin(theta0) e^{-lambda t}, gamma(t) = Z* + (r/r0)(gamma0 - Z*) + Z* r (theta -
// theta0), r = tan(theta). Each start (tilt 20 deg, depth gamma0 = Zmin or Zmax) costs
// (theta_T / theta0 + |gamma_T - Z*| / |gamma0 - Z*|) / 2 at T = 3 / lambda.
TEST(Layout, ConvergenceTermMatchesTheClosedFormOnPlane3d) {
  LayoutProblem p = default_problem({{LayoutObjective::kConvergence, 1.0}});
  p.features = FeatureSetKind::kPlane3d;
  const LayoutEvaluator ev(p);
  const LayoutEvaluation e = ev.evaluate(ev.nominal_cross());
  const double lambda = p.scenario.controller.gain, T = 3.0 / lambda, Zs = 0.6;
  const double th0 = p.convergence_tilt_deg * kDegToRad, r0 = std::tan(th0);
  const double th = std::asin(std::sin(th0) * std::exp(-lambda * T)), r = std::tan(th);
  double expected = 0.0;
  for (const double g0 : {p.min_depth, p.max_depth}) {
    const double g = Zs + (r / r0) * (g0 - Zs) + Zs * r * (th - th0);
    expected += 0.5 * (th / th0 + std::abs(g - Zs) / std::abs(g0 - Zs)) / 2;
  }
  EXPECT_EQ(e.converged_runs, 8);
  EXPECT_DOUBLE_EQ(e.convergence_horizon, T);
  EXPECT_NEAR(e.terms[int(LayoutObjective::kConvergence)], expected, 1e-6 * expected);
}

// Without errors in the box the equilibrium is the goal (s* from the model): zero tilt.
TEST(Layout, WorstTiltIsZeroForAnEmptyBox) {
  LayoutProblem p = default_problem({{LayoutObjective::kWorstTilt, 1.0}});
  p.box_rotation_deg = p.box_translation = p.box_focal = p.box_principal_px = 0.0;
  const LayoutEvaluator ev(p);
  const LayoutEvaluation e = ev.evaluate(ev.nominal_cross());
  EXPECT_EQ(e.tilt_samples, 1);
  EXPECT_EQ(e.tilt_failures, 0);
  EXPECT_LT(e.worst_tilt_deg, 1e-9);
}

// The worst case over the box is taken on the 2m axis extremes, the corner the linear model
// predicts and a vertex climb from it; for the cross and for a tilted layout it must match the
// maximum over all 2^9 corners (brute force with find_equilibrium) to 1% (on the cross and the
// tilted layout the climb reaches the worst corner exactly; the linear prediction alone is 2.6%
// short on the cross, because the focal error acts only through products with the others).
TEST(Layout, PredictedWorstCornerMatchesTheBruteForceMaximum) {
  const LayoutProblem p = default_problem({{LayoutObjective::kWorstTilt, 1.0}});
  const LayoutEvaluator ev(p);
  LaserSensor<double> tilted = ev.regular_polygon();
  for (auto& l : tilted)
    l.direction = Eigen::Vector3d(0.3 * l.origin.x(), 0.3 * l.origin.y(), 1).normalized();
  // ... and for a layout optimised on this estimate (which could exploit its blind spots).
  LayoutSearchOptions o = quiet_search();
  o.starts = 1;
  o.global_evaluations = 300;
  o.local_evaluations = 200;
  const LaserSensor<double> optimised = optimise_layout(ev, o).sensor;
  for (const LaserSensor<double>& sensor : {ev.nominal_cross(), tilted, optimised}) {
    const LayoutEvaluation e = ev.evaluate(sensor);
    ASSERT_EQ(e.tilt_failures, 0);
    EXPECT_GE(e.tilt_samples, 28);
    EXPECT_LE(e.tilt_samples, 37);
    Scenario base = ev.scenario_with(sensor);
    base.task.desired = DesiredSource::kModel;
    const Pose<double>& d = ev.desired_pose();
    base.task.desired_position = d.p;
    base.task.desired_rotation_deg = so3_log<double>(d.R) / kDegToRad;
    base.task.initial_position = d.p;
    base.task.initial_rotation_deg = *base.task.desired_rotation_deg;
    double brute = 0.0;
    for (unsigned mask = 0; mask < 512; ++mask) {
      Scenario s = base;
      auto sign = [&](int i) { return (mask >> i) & 1u ? 1.0 : -1.0; };
      for (int i = 0; i < 3; ++i) s.errors.sensor_rotation_deg(i) = sign(i) * p.box_rotation_deg;
      for (int i = 0; i < 3; ++i) s.errors.sensor_translation(i) = sign(3 + i) * p.box_translation;
      s.errors.fx_scale = s.errors.fy_scale = 1 + sign(6) * p.box_focal;
      s.errors.u0_offset = sign(7) * p.box_principal_px;
      s.errors.v0_offset = sign(8) * p.box_principal_px;
      EquilibriumOptions o;
      o.start_from_simulation = false;
      const EquilibriumResult eq = find_equilibrium(build_servo_system(s), o);
      ASSERT_TRUE(eq.found) << mask;
      brute = std::max(brute, std::abs(eq.tilt_deg));
    }
    EXPECT_LE(e.worst_tilt_deg, brute * (1 + 1e-9)) << e.worst_tilt_sample;
    EXPECT_GE(e.worst_tilt_deg, 0.99 * brute) << e.worst_tilt_sample;
    std::printf("worst tilt: estimate %.6f deg (%d equilibria), brute force %.6f deg\n",
                e.worst_tilt_deg, e.tilt_samples, brute);
  }
}

TEST(Layout, EncodeDecodeAndSymmetry) {
  LayoutProblem p = default_problem({{LayoutObjective::kConditioning, 1.0}}, 5);
  const LayoutEvaluator general(p);
  std::vector<double> z(general.dimension());
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = 0.9 * std::sin(1.7 * double(i) + 0.3);
  const LaserSensor<double> s = general.decode(z);
  ASSERT_EQ(s.size(), 5u);
  const std::vector<double> back = general.encode(s);
  for (std::size_t i = 0; i < z.size(); ++i) EXPECT_NEAR(back[i], z[i], 1e-12) << i;
  for (const auto& l : s) {
    EXPECT_NEAR(l.direction.norm(), 1.0, 1e-15);
    EXPECT_EQ(l.origin.z(), p.mount_z);
  }
  p.symmetric = true;
  const LayoutEvaluator sym(p);
  ASSERT_EQ(sym.dimension(), 4);
  const LaserSensor<double> r = sym.decode({0.5, 0.2, -0.4, 0.7});
  const Eigen::Matrix3d Rz = so3_exp<double>(Eigen::Vector3d(0, 0, 2 * kPi / 5));
  for (int k = 0; k < 5; ++k) {
    EXPECT_LT((Rz * r[k].origin - r[(k + 1) % 5].origin).norm(), 1e-15);
    EXPECT_LT((Rz * r[k].direction - r[(k + 1) % 5].direction).norm(), 1e-15);
  }
  // The regular polygon encodes exactly (origins on the disc, parallel directions).
  const std::vector<double> zr = sym.encode(sym.regular_polygon());
  EXPECT_NEAR(zr[0], p.scenario.sensor.half_width / p.mount_radius, 1e-15);
  EXPECT_EQ(zr[2], 0.0);
}

TEST(Layout, BadSettingsAreOneLineErrors) {
  LayoutProblem p = default_problem({{LayoutObjective::kConditioning, 1.0}});
  p.lasers = 9;
  EXPECT_THROW(LayoutEvaluator{p}, LayoutError);
  p.lasers = 4;
  p.features = FeatureSetKind::kDecoupled;  // a cross-only set
  try {
    LayoutEvaluator{p};
    ADD_FAILURE();
  } catch (const LayoutError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("features: ", 0), 0u) << e.what();
  }
  p.features = FeatureSetKind::kPoints;
  p.objectives.push_back({LayoutObjective::kConditioning, 2.0});
  EXPECT_THROW(LayoutEvaluator{p}, LayoutError);  // twice
  p.objectives = {};
  EXPECT_THROW(LayoutEvaluator{p}, LayoutError);
  p.objectives = {{LayoutObjective::kNoise, 1.0}};
  p.scenario.surface.type = SurfaceType::kSphere;
  EXPECT_THROW(LayoutEvaluator{p}, LayoutError);
}

// ---------------------------------------------------------------------------------------------
// The search (N = 4): feasible, at least as good as the nominal cross on the optimised objective.
TEST(Layout, OptimisedLayoutIsFeasibleAndAtLeastAsGoodAsTheCross) {
  for (const LayoutObjective objective :
       {LayoutObjective::kConditioning, LayoutObjective::kDecoupling, LayoutObjective::kNoise,
        LayoutObjective::kWorstTilt}) {
    const LayoutProblem p = default_problem({{objective, 1.0}});
    const LayoutEvaluator ev(p);
    LayoutSearchOptions o = quiet_search();
    if (objective == LayoutObjective::kWorstTilt) {  // 0.8 ms per evaluation: a smaller budget
      o.starts = 1;
      o.global_evaluations = 300;
      o.local_evaluations = 200;
    }
    const LayoutResult r = optimise_layout(ev, o);
    const LayoutEvaluation cross = ev.evaluate(ev.nominal_cross(), true);
    ASSERT_TRUE(cross.feasible);
    EXPECT_TRUE(r.evaluation.feasible) << to_string(objective);
    EXPECT_LE(r.evaluation.max_violation, 1e-9);
    EXPECT_GE(r.evaluation.image_margin_px, p.image_margin_px - 1e-6);
    EXPECT_GE(r.evaluation.min_separation_px, p.min_separation_px - 1e-6);
    EXPECT_LE(r.evaluation.max_origin_radius, p.mount_radius * (1 + 1e-9));
    EXPECT_LE(r.evaluation.max_direction_tilt_deg, p.max_tilt_deg * (1 + 1e-9));
    EXPECT_LE(r.evaluation.objective, cross.objective * (1 + 1e-12)) << to_string(objective);
    // The evaluation is that of the sensor read back from the written scenario.
    const LayoutEvaluation again =
        ev.evaluate(LayoutEvaluator::sensor_of(parse_scenario(r.scenario_toml)), true);
    EXPECT_EQ(again.objective, r.evaluation.objective);
  }
}

// Same seed, same result (bitwise); five seeds within 1% on the conditioning objective.
TEST(Layout, SeedsAgreeOnTheConditioningObjective) {
  const LayoutEvaluator ev(default_problem({{LayoutObjective::kConditioning, 1.0}}));
  std::vector<double> best;
  for (unsigned long seed = 1; seed <= 5; ++seed)
    best.push_back(optimise_layout(ev, quiet_search(seed)).evaluation.objective);
  const double lo = *std::min_element(best.begin(), best.end());
  const double hi = *std::max_element(best.begin(), best.end());
  EXPECT_LE(hi / lo - 1, 0.01) << lo << " .. " << hi;
  EXPECT_LT(hi, 0.93 * (1 - 0.07));  // clearly better than the cross (0.9293)
  const LayoutResult a = optimise_layout(ev, quiet_search(3));
  EXPECT_EQ(a.evaluation.objective, best[2]);
  EXPECT_EQ(a.scenario_toml, optimise_layout(ev, quiet_search(3)).scenario_toml);
}

// General and symmetric searches with the global stage only / penalised DIRECT / a time budget.
TEST(Layout, SearchVariants) {
  const LayoutEvaluator ev(default_problem({{LayoutObjective::kNoise, 1.0}}, 3));
  LayoutSearchOptions o = quiet_search();
  o.global_algorithm = nlopt::GN_DIRECT_L;  // penalised
  o.symmetric_seed = false;
  o.starts = 1;
  const LayoutResult d = optimise_layout(ev, o);
  EXPECT_EQ(d.constraint_handling, "penalty");
  EXPECT_TRUE(d.evaluation.feasible);
  // A time budget: the search stops on it (10^8 evaluations are out of reach in 0.3 s) and
  // still returns its best feasible layout. How long it took is not asserted (machine speed).
  o = quiet_search();
  o.max_seconds = 0.3;
  o.global_evaluations = 100000000;
  const LayoutResult t = optimise_layout(ev, o);
  EXPECT_TRUE(t.time_limited);
  EXPECT_TRUE(t.evaluation.feasible);
  EXPECT_GT(t.evaluations, 0);
  EXPECT_LT(t.evaluations, o.global_evaluations);
}

// Closed loop on an optimised layout: a simulation converges, and over a small grid of
// misalignments the equilibria are found and locally stable.
TEST(Layout, ClosedLoopOnTheOptimisedLayout) {
  const LayoutEvaluator ev(default_problem({{LayoutObjective::kConditioning, 1.0}}));
  const LayoutResult r = optimise_layout(ev, quiet_search());
  const Scenario s = parse_scenario(r.scenario_toml);
  const SimulationResult sim = simulate(build_servo_system(s), {PlantKind::kFullPose, false});
  EXPECT_TRUE(sim.summary.converged) << to_string(sim.summary.reason);
  EXPECT_LT(sim.summary.final_error_norm, s.simulation.tolerance);
  EXPECT_LT(sim.summary.final_tilt_deg, 1e-3);
  for (const double rx : {-0.2, 0.0, 0.2})
    for (const double u0 : {-2.0, 0.0, 2.0}) {
      Scenario e = s;
      e.task.desired = DesiredSource::kModel;
      e.errors.sensor_rotation_deg(0) = rx;
      e.errors.u0_offset = u0;
      const ServoSystem sys = build_servo_system(e);
      const EquilibriumResult eq = find_equilibrium(sys);
      ASSERT_TRUE(eq.found) << rx << " " << u0;
      EXPECT_EQ(local_stability(sys, eq).verdict, StabilityVerdict::kStable) << rx << " " << u0;
      if (rx == 0 && u0 == 0) {
        EXPECT_LT(eq.tilt_deg, 1e-9);
      }
    }
}

// ---------------------------------------------------------------------------------------------
// The CLI.

using namespace slvs::testing;

class LayoutCli : public CliFixture {};

// The problem a report.json describes (its settings), to re-evaluate a layout independently.
LayoutProblem problem_of(const json& report, const Scenario& scenario) {
  LayoutProblem p;
  p.scenario = scenario;
  p.features = *enum_from_string<FeatureSetKind>(report["features"].get<std::string>());
  for (const auto& o : report["objective"])
    p.objectives.push_back({*enum_from_string<LayoutObjective>(o["name"].get<std::string>()),
                            o["weight"].get<double>()});
  p.lasers = report["lasers"];
  p.symmetric = report["symmetric"];
  p.mount_radius = report["design_space"]["mount_radius"];
  p.mount_z = report["design_space"]["mount_z"];
  p.max_tilt_deg = report["design_space"]["max_tilt_deg"];
  const json& c = report["constraints"];
  p.min_depth = c["min_depth"], p.max_depth = c["max_depth"];
  p.plane_tilt_deg = c["plane_tilt_deg"], p.tilt_azimuths = c["tilt_azimuths"];
  p.image_margin_px = c["image_margin_px"], p.min_separation_px = c["min_separation_px"];
  p.min_origin_separation = c["min_origin_separation"];
  const json& s = report["settings"];
  p.noise_px = s["noise_px"], p.box_rotation_deg = s["box_rotation_deg"];
  p.box_translation = s["box_translation"], p.box_focal = s["box_focal"];
  p.box_principal_px = s["box_principal_px"];
  p.convergence_tilt_deg = s["convergence_tilt_deg"];
  p.convergence_azimuths = s["convergence_azimuths"];
  p.convergence_time_constants = s["convergence_time_constants"];
  return p;
}

TEST_F(LayoutCli, OptimiseWritesAReproducibleLayoutThatSimulatesAndSweeps) {
  RunResult r = slvs("optimise --scenario " + sh_quote(kDefaultScenario) +
                     " --objective conditioning --objective noise=0.01 --seed 2 --out opt --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  expect_files("opt", {"layout.toml", "report.json", "layout.png"});
  const json report = read_json("opt/report.json");
  EXPECT_EQ(report["features"], "points");
  EXPECT_TRUE(report["best"]["constraint_margins"]["feasible"].get<bool>());
  EXPECT_LE(report["best"]["objective"].get<double>(),
            report["nominal_cross"]["objective"].get<double>());
  EXPECT_EQ(report["search"]["seed"], 2);
  EXPECT_GT(report["search"]["evaluations"].get<long>(), 0);

  // layout.toml: the input scenario with the explicit sensor; re-evaluated independently it gives
  // the report's numbers (every term, 1e-12 relative).
  const Scenario layout = load_scenario_file(dir_ / "opt/layout.toml");
  EXPECT_EQ(layout.sensor.layout, SensorLayout::kExplicit);
  ASSERT_EQ(layout.sensor.lasers.size(), 4u);
  EXPECT_EQ(layout.task.features, FeatureSetKind::kPoints);
  const Scenario input = load_scenario_file(kDefaultScenario);
  EXPECT_EQ(layout.task.initial_position, input.task.initial_position);
  EXPECT_EQ(layout.controller.gain, input.controller.gain);
  const LayoutEvaluator ev(problem_of(report, input));
  const LayoutEvaluation e = ev.evaluate(LayoutEvaluator::sensor_of(layout), true);
  EXPECT_LE(rel(e.objective, report["best"]["objective"].get<double>()), 1e-12);
  for (int i = 0; i < kLayoutObjectiveCount; ++i) {
    const char* name = to_string(LayoutObjective(i));
    EXPECT_LE(rel(e.terms[i], report["best"]["terms"][name].get<double>()), 1e-12) << name;
  }
  EXPECT_LE(
      rel(e.image_margin_px, report["best"]["constraint_margins"]["image_margin_px"].get<double>()),
      1e-12);

  // slvs simulate accepts it and converges.
  r = slvs("simulate --scenario opt/layout.toml --out sim");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json summary = read_json("sim/summary.json");
  EXPECT_TRUE(summary["converged"].get<bool>());
  EXPECT_EQ(summary["feature_set"], "points");

  // slvs sweep over a small grid of errors (s* from the model): the equilibria it reports are
  // those find_equilibrium gives on the same scenarios.
  r = slvs(
      "sweep --scenario opt/layout.toml --param 'errors.sensor_rotation_deg[0]=-0.2:0.2:3' "
      "--param 'errors.u0_offset=-2:2:3' --set 'task.desired=\"model\"' --out sweep "
      "--no-plot --quiet --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream csv(read_text(dir_ / "sweep/sweep.csv"));
  std::string header, line;
  std::getline(csv, header);
  auto split = [](const std::string& s) {
    std::vector<std::string> cells;
    std::stringstream in(s);
    for (std::string c; std::getline(in, c, ',');) cells.push_back(c);
    return cells;
  };
  const std::vector<std::string> names = split(header);
  auto column = [&](const std::string& n) {
    return std::size_t(std::find(names.begin(), names.end(), n) - names.begin());
  };
  int rows = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> cells = split(line);
    ASSERT_EQ(cells[column("outcome")], "ok") << line;
    Scenario s = layout;
    s.task.desired = DesiredSource::kModel;
    s.errors.sensor_rotation_deg(0) = std::stod(cells[column("errors.sensor_rotation_deg[0]")]);
    s.errors.u0_offset = std::stod(cells[column("errors.u0_offset")]);
    const EquilibriumResult eq = find_equilibrium(build_servo_system(s));
    ASSERT_TRUE(eq.found);
    EXPECT_NEAR(std::stod(cells[column("eq_tilt_deg")]), eq.tilt_deg, 1e-9) << line;
    EXPECT_EQ(cells[column("stability")], "stable");
    ++rows;
  }
  EXPECT_EQ(rows, 9);
}

TEST_F(LayoutCli, ErrorsAreOneLineWithExitTwoAndNoOutputs) {
  const std::string base = "optimise --scenario " + sh_quote(kDefaultScenario) + " --out out ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--objective bogus", "--objective: unknown objective \"bogus\""},
      {"--objective conditioning=-1", "the weight must be a number > 0"},
      {"--objective conditioning --lasers 9", "lasers: must be between 3 and 8, got 9"},
      {"--objective conditioning --lasers 2", "lasers: must be between 3 and 8, got 2"},
      {"--objective conditioning --features decoupled", "--features: must be plane3d or points"},
      {"--objective conditioning --global bogus", "--global: unknown global algorithm"},
      {"--objective conditioning --margin 300 --starts 1 --global-evals 200 --local-evals 100",
       "no feasible layout found"},
      {"--objective conditioning --max-depth 0.1", "max_depth: must be >= min_depth"},
      {"", "--objective is required"},
  };
  for (const auto& [args, what] : cases) {
    SCOPED_TRACE(args);
    expect_error_line(slvs(base + args), what);
    EXPECT_FALSE(fs::exists(dir_ / "out")) << args;
    for (const auto& entry : fs::directory_iterator(dir_))
      EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos);
  }
}

}  // namespace
}  // namespace slvs
