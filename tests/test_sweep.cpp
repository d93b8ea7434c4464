// Parameter sweeps (analysis/sweep.hpp, parallel/point_runner.hpp, `slvs sweep`): ranges and
// points, one point against a direct computation, determinism over thread counts, bad input,
// and resuming a run that crashed at a known point (fault injection).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <slvs/analysis/sweep.hpp>
#include <slvs/scenario/scenario_toml.hpp>

#include "cli_fixture.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using slvs::AnalysisError;
using slvs::ParamRange;

const std::string kDefaultScenario = std::string(SLVS_SOURCE_DIR) + "/scenarios/default.toml";

slvs::Scenario default_scenario() {
  return slvs::parse_scenario(slvs::default_scenario_toml(), {}, "default.toml");
}

// ----------------------------------------------------------------------------- ranges

TEST(ParamRange, Parses) {
  ParamRange r = slvs::parse_param_range("controller.gain=0.5:2:4", "--param", true);
  EXPECT_EQ(r.key, "controller.gain");
  EXPECT_EQ(r.lo, 0.5);
  EXPECT_EQ(r.hi, 2.0);
  EXPECT_EQ(r.count, 4);
  r = slvs::parse_param_range(" errors.sensor_rotation_deg[1] = -1e-1 : +2 : 1 ", "--param", true);
  EXPECT_EQ(r.key, "errors.sensor_rotation_deg[1]");
  EXPECT_EQ(r.lo, -0.1);
  EXPECT_EQ(r.hi, 2.0);
  EXPECT_EQ(r.count, 1);
  r = slvs::parse_param_range("a=1:1", "--param", false);  // Monte Carlo box
  EXPECT_EQ(r.count, 0);
  r = slvs::parse_param_range("a=1:3:7", "--param", false);  // N allowed, ignored later
  EXPECT_EQ(r.count, 7);
}

TEST(ParamRange, RejectsMalformed) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"controller.gain", "expected KEY=LO:HI:N"},
      {"=0:1:2", "empty key"},
      {"a=0:1", "missing the number of values"},
      {"a=0:1:2:3", "expected KEY=LO:HI:N"},
      {"a=2:1:3", "LO > HI"},
      {"a=0:1:0", "N must be >= 1"},
      {"a=0:1:-2", "N must be >= 1"},
      {"a=0:1:2.5", "N is not an integer"},
      {"a=x:1:2", "LO is not a finite number"},
      {"a=0:nan:2", "HI is not a finite number"},
      {"a=0:inf:2", "HI is not a finite number"},
      {"a=0:1e999:2", "HI is not a finite number"},
      {"a=0:1:", "N is not an integer"},
  };
  for (const auto& [text, what] : cases) {
    try {
      (void)slvs::parse_param_range(text, "--param", true);
      ADD_FAILURE() << "no error for " << text;
    } catch (const AnalysisError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind("--param '" + text + "'", 0), 0u) << message;
      EXPECT_NE(message.find(what), std::string::npos) << text << ": " << message;
    }
  }
}

TEST(Grid, ValuesAndIndices) {
  const ParamRange r{"k", -1.0, 2.0, 4};
  EXPECT_EQ(slvs::grid_value(r, 0), -1.0);
  EXPECT_EQ(slvs::grid_value(r, 1), 0.0);
  EXPECT_EQ(slvs::grid_value(r, 2), 1.0);
  EXPECT_EQ(slvs::grid_value(r, 3), 2.0);  // HI exactly
  const ParamRange odd{"k", 0.1, 0.7, 7};
  EXPECT_EQ(slvs::grid_value(odd, 6), 0.7);
  EXPECT_NEAR(slvs::grid_value(odd, 3), 0.4, 1e-16);
  EXPECT_EQ(slvs::grid_value({"k", 3.0, 5.0, 1}, 0), 3.0);

  const std::vector<int> counts{2, 3, 4};
  EXPECT_EQ(slvs::grid_size(counts), 24u);
  // Row-major, last axis fastest.
  EXPECT_EQ(slvs::grid_indices(counts, 0), (std::vector<int>{0, 0, 0}));
  EXPECT_EQ(slvs::grid_indices(counts, 1), (std::vector<int>{0, 0, 1}));
  EXPECT_EQ(slvs::grid_indices(counts, 4), (std::vector<int>{0, 1, 0}));
  EXPECT_EQ(slvs::grid_indices(counts, 23), (std::vector<int>{1, 2, 3}));
}

TEST(MonteCarlo, CounterBasedAndUniform) {
  const std::vector<ParamRange> boxes{{"a", 0.0, 1.0, 0}, {"b", -3.0, -1.0, 0}, {"c", 2.0, 2.0, 0}};
  // Point i depends on (seed, i) only: drawing in another order gives the same values.
  std::vector<std::vector<double>> forward, backward(2000);
  for (std::size_t i = 0; i < 2000; ++i) forward.push_back(slvs::monte_carlo_values(boxes, 42, i));
  for (std::size_t i = 2000; i-- > 0;) backward[i] = slvs::monte_carlo_values(boxes, 42, i);
  EXPECT_EQ(forward, backward);
  EXPECT_NE(slvs::monte_carlo_values(boxes, 43, 0), forward[0]);
  double mean_a = 0.0, mean_b = 0.0;
  for (const auto& v : forward) {
    ASSERT_EQ(v.size(), 3u);
    EXPECT_GE(v[0], 0.0);
    EXPECT_LT(v[0], 1.0);
    EXPECT_GE(v[1], -3.0);
    EXPECT_LT(v[1], -1.0);
    EXPECT_EQ(v[2], 2.0);
    mean_a += v[0] / 2000;
    mean_b += v[1] / 2000;
  }
  // Standard error of the mean: 0.289 / sqrt(2000) = 0.0065 (a), 0.013 (b); 4 sigma.
  EXPECT_NEAR(mean_a, 0.5, 0.026);
  EXPECT_NEAR(mean_b, -2.0, 0.052);
}

TEST(Csv, QuotedCellsRoundTrip) {
  const std::vector<std::string> cells{"plain", "a, b", "say \"hi\"", "", "x"};
  std::string row;
  for (std::size_t i = 0; i < cells.size(); ++i) row += (i ? "," : "") + slvs::csv_text(cells[i]);
  EXPECT_EQ(row, "plain,\"a, b\",\"say \"\"hi\"\"\",,x");
  EXPECT_EQ(slvs::csv_split(row), cells);
  EXPECT_EQ(slvs::csv_text("line\nbreak\ttab"), "line break tab");
}

// ----------------------------------------------------------------------------- points

TEST(SweepPoint, MatchesDirectComputation) {
  const slvs::Scenario base = default_scenario();
  slvs::SweepOptions o;
  o.params = {{"controller.gain", 0.5, 2.0, 3}};
  ASSERT_EQ(slvs::sweep_size(o), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const slvs::SweepPoint p = slvs::sweep_point(base, o, i);
    const double gain = 0.5 + 0.75 * double(i);
    ASSERT_EQ(p.values, std::vector<double>{gain});
    ASSERT_EQ(p.outcome, slvs::SweepOutcome::kOk) << p.message;
    const slvs::ServoSystem sys =
        slvs::build_servo_system(slvs::with_scenario_number(base, "controller.gain", gain));
    const slvs::EquilibriumResult eq = slvs::find_equilibrium(sys);
    const slvs::StabilityResult st = slvs::local_stability(sys, eq);
    const slvs::SimulationResult sim = slvs::simulate(sys, {slvs::PlantKind::kFullPose, false});
    // Same computation, same bits.
    EXPECT_EQ(p.equilibrium.kind, eq.kind);
    EXPECT_EQ(p.equilibrium.tilt_deg, eq.tilt_deg);
    EXPECT_EQ(p.equilibrium.depth, eq.depth);
    EXPECT_EQ(p.stability.max_real_part, st.max_real_part);
    EXPECT_EQ(p.simulation.t_final, sim.summary.t_final);
    EXPECT_EQ(p.simulation.reason, sim.summary.reason);
    // Perfect conditions, L_hat = L*: the equilibrium is the desired pose, the linearisation
    // there is -lambda L*^+ L = -lambda I (math.md section 7.2).
    EXPECT_EQ(eq.kind, slvs::EquilibriumKind::kConverged);
    EXPECT_NEAR(eq.tilt_error_deg, 0.0, 1e-9);
    EXPECT_NEAR(eq.depth_error, 0.0, 1e-9);
    EXPECT_EQ(st.verdict, slvs::StabilityVerdict::kStable);
    EXPECT_NEAR(st.max_real_part, -gain, 1e-9);
    EXPECT_NEAR(st.min_interaction_real_part, 1.0, 1e-9);
    // The CSV cells of the point.
    const std::vector<std::string> cells =
        slvs::csv_split(slvs::sweep_cells(slvs::sweep_record(p)));
    const std::vector<std::string> columns = slvs::sweep_columns(o);
    ASSERT_EQ(cells.size() + 1, columns.size());
    EXPECT_EQ(std::stod(cells[0]), gain);
    EXPECT_EQ(cells[1], "ok");
    EXPECT_EQ(cells[3], "converged");
    EXPECT_EQ(cells[9], "stable");
    EXPECT_EQ(std::stod(cells[10]), st.max_real_part);  // 17 digits: exact round trip
  }
}

TEST(SweepPoint, InvalidScenarioIsARow) {
  const slvs::Scenario base = default_scenario();
  slvs::SweepOptions o;
  o.params = {{"task.desired_depth", 0.05, 0.65, 3}, {"camera.width", 300.5, 640, 2}};
  // (0.05, 300.5): integer key; (0.05, 640): spots outside the image at the desired pose.
  slvs::SweepPoint p = slvs::sweep_point(base, o, 0);
  EXPECT_EQ(p.outcome, slvs::SweepOutcome::kInvalid);
  EXPECT_NE(p.message.find("camera.width: must be an integer"), std::string::npos) << p.message;
  p = slvs::sweep_point(base, o, 1);
  EXPECT_EQ(p.outcome, slvs::SweepOutcome::kInvalid);
  EXPECT_NE(p.message.find("outside_image"), std::string::npos) << p.message;
  const std::vector<std::string> cells = slvs::csv_split(slvs::sweep_cells(slvs::sweep_record(p)));
  ASSERT_EQ(cells.size() + 1, slvs::sweep_columns(o).size());
  for (std::size_t c = 4; c < cells.size(); ++c) EXPECT_EQ(cells[c], "") << c;
  EXPECT_EQ(slvs::sweep_point(base, o, 5).outcome, slvs::SweepOutcome::kOk);
}

TEST(SweepOptions, Checked) {
  const slvs::Scenario base = default_scenario();
  auto fails = [&](const slvs::SweepOptions& o, const std::string& what) {
    try {
      slvs::check_sweep_options(base, o);
      ADD_FAILURE() << "no error for " << what;
    } catch (const AnalysisError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  slvs::SweepOptions o;
  fails(o, "at least one parameter");
  o.params = {{"controller.gian", 0, 1, 2}};
  fails(o, "not a numeric scenario key");
  o.params = {{"surface.normal", 0, 1, 2}};  // an array, not a number
  fails(o, "not a numeric scenario key");
  o.params = {{"task.features", 0, 1, 2}};
  fails(o, "not a numeric scenario key");
  o.params = {{"controller.gain", 0, 1, 2}, {"controller.gain", 0, 1, 2}};
  fails(o, "given twice");
  o.params = {{"controller.gain", 0, 1, 0}};
  fails(o, "missing the number of values");
}

TEST(RunPoints, RowsInIndexOrderWhateverTheThreads) {
  const auto compute = [](std::size_t i) {
    // Uneven work so that threads finish out of order.
    double x = 0.0;
    for (std::size_t k = 0; k < (i % 7) * 20000; ++k) x += std::sin(double(k));
    return std::to_string(i * i) + "," + (x > 1e300 ? "never" : "v");
  };
  slvs::PointRunOptions o;
  o.progress = false;
  o.threads = 1;
  const slvs::PointRunResult one = slvs::run_points(200, compute, o);
  o.threads = 4;
  const slvs::PointRunResult four = slvs::run_points(200, compute, o);
  ASSERT_EQ(one.rows.size(), 200u);
  EXPECT_EQ(one.rows, four.rows);
  EXPECT_EQ(one.rows[13], "13,169,v");
  EXPECT_EQ(four.threads, 4);
  EXPECT_EQ(four.computed, 200u);
}

// ----------------------------------------------------------------------------- command line

using namespace slvs::testing;

class SweepCli : public CliFixture {};

const std::string kScenarioArg = "--scenario " + sh_quote(kDefaultScenario);

TEST_F(SweepCli, OneParameterOutputs) {
  const RunResult r = slvs("sweep " + kScenarioArg + " --param controller.gain=0.5:2:4 --out S");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = study_rows("S", "sweep");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0],
            "index,controller.gain,outcome,message,eq_kind,eq_tilt_deg,eq_depth,eq_tilt_error_deg,"
            "eq_depth_error,eq_error_norm,stability,stability_max_real,lhat_l_min_real,"
            "sim_reason,sim_detail,sim_converged,sim_t_final,sim_final_tilt_deg,sim_final_depth,"
            "sim_final_error_norm");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto cells = slvs::csv_split(rows[i]);
    ASSERT_EQ(cells.size(), 20u) << rows[i];
    EXPECT_EQ(cells[0], std::to_string(i - 1));
    EXPECT_EQ(std::stod(cells[1]), 0.5 + 0.5 * double(i - 1));
    EXPECT_EQ(cells[4], "converged");
    EXPECT_EQ(cells[10], "stable");
    EXPECT_NEAR(std::stod(cells[11]), -std::stod(cells[1]), 1e-9);
  }
  const json summary = read_json("S/summary.json");
  EXPECT_EQ(summary["command"], "sweep");
  EXPECT_EQ(summary["mode"], "grid");
  EXPECT_EQ(summary["points"], 4);
  EXPECT_EQ(summary["counts"]["outcome"]["ok"], 4);
  EXPECT_EQ(summary["counts"]["stability"]["stable"], 4);
  EXPECT_EQ(summary["timing"]["computed"], 4);
  EXPECT_EQ(summary["timing"]["processes"], 1);
  EXPECT_NE(r.out.find("4 points"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("sweep: 4 points in"), std::string::npos) << r.err;  // progress summary
  EXPECT_EQ(entries({"S"}), std::vector<std::string>{});  // no journal, no staging
}

TEST_F(SweepCli, HeatMapsCurvesAndMonteCarloPlots) {
  RunResult r = slvs("sweep " + kScenarioArg +
                     " --param controller.gain=0.5:2:3 --param 'errors.u0_offset=-5:5:3' --out H "
                     "--quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;  // --quiet
  expect_png(dir_ / "H" / "sweep.png");
  EXPECT_EQ(lines(read_text(dir_ / "H" / "sweep.csv")).size(), 10u);
  r = slvs("sweep " + kScenarioArg +
           " --param controller.gain=0.5:2:2 --param errors.u0_offset=-5:5:2 "
           "--param errors.v0_offset=0:3:2 --out C --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_png(dir_ / "C" / "sweep.png");
  r = slvs("sweep " + kScenarioArg +
           " --param controller.gain=0.5:2 --param errors.u0_offset=-5:5 --samples 6 --seed 3 "
           "--out M --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_png(dir_ / "M" / "sweep.png");
  const json summary = read_json("M/summary.json");
  EXPECT_EQ(summary["mode"], "monte_carlo");
  EXPECT_EQ(summary["seed"], 3);
  EXPECT_EQ(summary["samples"], 6);
}

TEST_F(SweepCli, ByteIdenticalForAnyThreadCount) {
  const std::string grid =
      "sweep " + kScenarioArg +
      " --param controller.gain=0.6:1.8:4 --param 'errors.sensor_rotation_deg[1]=-0.5:0.5:3'"
      " --no-plot --quiet";
  // Runs `args --out out`, which must succeed.
  const auto run_to = [&](const std::string& args, const std::string& out) {
    ASSERT_EQ(slvs(args + " --out " + out).exit_code, 0) << args;
  };
  const auto csv = [&](const std::string& out) { return read_text(dir_ / out / "sweep.csv"); };
  for (int threads : {1, 2, 3})
    ASSERT_NO_FATAL_FAILURE(
        run_to(grid + " --threads " + std::to_string(threads), "G" + std::to_string(threads)));
  const std::string g1 = csv("G1");
  EXPECT_EQ(lines(g1).size(), 13u);
  EXPECT_EQ(g1, csv("G2"));
  EXPECT_EQ(g1, csv("G3"));

  const std::string mc = "sweep " + kScenarioArg +
                         " --param controller.gain=0.6:1.8 --param errors.u0_offset=-8:8"
                         " --samples 8 --no-plot --quiet";
  ASSERT_NO_FATAL_FAILURE(run_to(mc + " --seed 11 --threads 1", "M1"));
  ASSERT_NO_FATAL_FAILURE(run_to(mc + " --seed 11 --threads 2", "M2"));
  ASSERT_NO_FATAL_FAILURE(run_to(mc + " --seed 12 --threads 2", "M3"));
  const std::string m1 = csv("M1");
  EXPECT_EQ(m1, csv("M2"));
  EXPECT_NE(m1, csv("M3"));
  // The drawn values are those of monte_carlo_values.
  const std::vector<ParamRange> boxes{{"controller.gain", 0.6, 1.8, 0},
                                      {"errors.u0_offset", -8, 8, 0}};
  const auto rows = lines(m1);
  ASSERT_EQ(rows.size(), 9u);
  for (std::size_t i = 0; i < 8; ++i) {
    const auto cells = slvs::csv_split(rows[i + 1]);
    const std::vector<double> v = slvs::monte_carlo_values(boxes, 11, i);
    EXPECT_EQ(std::stod(cells[1]), v[0]);
    EXPECT_EQ(std::stod(cells[2]), v[1]);
  }
}

TEST_F(SweepCli, BadInputFailsCleanly) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--param controller.gain", "expected KEY=LO:HI:N"},
      {"--param controller.gain=2:1:3", "LO > HI"},
      {"--param controller.gain=0:1:0", "N must be >= 1"},
      {"--param controller.gain=a:1:3", "LO is not a finite number"},
      {"--param controller.gian=0:1:3", "controller.gian: unknown key"},
      {"--param controller.gain=0:1", "missing the number of values"},
      {"", "at least one parameter"},
      {"--param controller.gain=0:1:2 --param controller.gain=0:1:2", "given twice"},
      {"--param controller.gain=0:1 --samples 0", "--samples: must be >= 1"},
      {"--param controller.gain=0:1:2 --seed 3", "--seed: only with --samples"},
      {"--param controller.gain=0:1:2 --threads 0", "--threads"},
      {"--param controller.gain=0:1:2 --set controller.gain=-1", "controller.gain: must be > 0"},
  };
  expect_each_fails_cleanly("sweep " + kScenarioArg, cases);
  const RunResult r = slvs("sweep --param controller.gain=0:1:2 --out X");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--scenario"), std::string::npos) << r.err;
}

// ----------------------------------------------------------------------------- resume

// The arguments of a 60-point sweep, before --out.
std::vector<std::string> resume_args(const std::string& threads) {
  return {"sweep",     "--scenario", kDefaultScenario, "--param", "controller.gain=0.5:3:60",
          "--threads", threads,      "--no-plot",      "--quiet"};
}

std::vector<std::string> with(std::vector<std::string> args, const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

// A run that crashes (SIGKILL, deterministic fault injection: SLVS_FAULT_KILL_AFTER_POINTS) right
// after its 25th journaled point, with two threads, then resumed: every point once, the same
// bytes as an uninterrupted run.
TEST_F(SweepCli, ResumeAfterACrashGivesTheUninterruptedResult) {
  const std::size_t points = 60, crash_after = 25;
  const int status = run_slvs(dir_, with(resume_args("2"), {"--out", "K"}),
                              {{"SLVS_FAULT_KILL_AFTER_POINTS", std::to_string(crash_after)}});
  ASSERT_TRUE(killed_by(status, SIGKILL))
      << "status " << status << ": " << read_text(dir_ / "bg.err");
  const fs::path journal = dir_ / "K.partial" / "journal.csv";
  ASSERT_EQ(count_lines(journal), crash_after);  // the journal is written before the crash
  EXPECT_FALSE(fs::exists(dir_ / "K"));          // the final directory appears only at the end

  // A torn last line (no newline) and a corrupt line are ignored on reload.
  {
    std::ofstream j(journal, std::ios::app | std::ios::binary);
    j << "59,9,ok,,garbage\t0123456789abcdef\n";  // wrong checksum
    j << "58,1.5,ok,,conv";                       // torn write
  }

  const std::string base_command =
      "sweep " + kScenarioArg + " --param controller.gain=0.5:3:60 --threads 1 --no-plot --quiet";
  // Without --resume the interrupted run is not silently discarded.
  RunResult r = slvs(base_command + " --out K");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("interrupted run"), std::string::npos) << r.err;
  // Other arguments: refused, naming the difference.
  r = slvs("sweep " + kScenarioArg +
           " --param controller.gain=0.5:3:59 --no-plot --quiet --resume --out K");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("used a different params"), std::string::npos) << r.err;
  r = slvs(base_command + " --set controller.gain_at_zero=4 --resume --out K");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("used a different scenario"), std::string::npos) << r.err;
  EXPECT_EQ(count_lines(journal), crash_after + 1);  // the journal survived the refusals

  r = slvs(base_command + " --resume --out K");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "K.partial"));
  const json summary = read_json("K/summary.json");
  EXPECT_EQ(summary["timing"]["resumed"].get<std::size_t>(), crash_after);
  EXPECT_EQ(summary["timing"]["computed"].get<std::size_t>(), points - crash_after);

  ASSERT_EQ(slvs(base_command + " --out U").exit_code, 0);
  const std::string resumed = read_text(dir_ / "K" / "sweep.csv");
  const auto rows = lines(resumed);
  ASSERT_EQ(rows.size(), points + 1);
  for (std::size_t i = 0; i < points; ++i)
    EXPECT_EQ(rows[i + 1].substr(0, rows[i + 1].find(',')), std::to_string(i));
  EXPECT_EQ(resumed, read_text(dir_ / "U" / "sweep.csv"));
}

// Two crashes in a row (the resumed run crashes too): the second resume still gives the
// uninterrupted result, and the crashes count only the points of their own run.
TEST_F(SweepCli, ResumeAfterTwoCrashes) {
  const std::vector<std::pair<std::string, std::string>> crash{
      {"SLVS_FAULT_KILL_AFTER_POINTS", "10"}};
  ASSERT_TRUE(killed_by(run_slvs(dir_, with(resume_args("1"), {"--out", "K"}), crash), SIGKILL));
  ASSERT_TRUE(killed_by(run_slvs(dir_, with(resume_args("2"), {"--resume", "--out", "K"}), crash),
                        SIGKILL));
  EXPECT_EQ(count_lines(dir_ / "K.partial" / "journal.csv"), 20u);
  ASSERT_EQ(run_slvs(dir_, with(resume_args("2"), {"--resume", "--out", "K"})), 0)
      << read_text(dir_ / "bg.err");
  EXPECT_EQ(read_json("K/summary.json")["timing"]["resumed"], 20);
  ASSERT_EQ(run_slvs(dir_, with(resume_args("1"), {"--out", "U"})), 0);
  EXPECT_EQ(read_text(dir_ / "K" / "sweep.csv"), read_text(dir_ / "U" / "sweep.csv"));
}

TEST_F(SweepCli, MalformedFaultInjectionIsAnError) {
  const RunResult r = slvs("sweep " + kScenarioArg + " --param controller.gain=1:2:2 --out F",
                           "SLVS_FAULT_KILL_AFTER_POINTS=x");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("SLVS_FAULT_KILL_AFTER_POINTS: expected a positive integer"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "F.partial"));
}

// The first run pauses, journal locked, after its first point (SLVS_FAULT_PAUSE_AFTER_POINTS:
// it writes a byte to one pipe, then waits on another), so the second run is certain to start
// while the first runs; the first one then finishes normally.
TEST_F(SweepCli, SecondRunOnTheSameOutputIsRefusedWhileTheFirstRuns) {
  int ready[2], resume[2];
  ASSERT_EQ(::pipe2(ready, O_CLOEXEC), 0);
  ASSERT_EQ(::pipe2(resume, O_CLOEXEC), 0);
  // The child's ends stay open across exec; the test's ends do not reach any child.
  ::fcntl(ready[1], F_SETFD, 0);
  ::fcntl(resume[0], F_SETFD, 0);
  const pid_t pid = start_slvs(
      dir_, with(resume_args("1"), {"--out", "L"}),
      {{"SLVS_FAULT_PAUSE_AFTER_POINTS", "1"},
       {"SLVS_FAULT_PAUSE_FDS", std::to_string(ready[1]) + "," + std::to_string(resume[0])}});
  ASSERT_GT(pid, 0);
  ::close(ready[1]);
  ::close(resume[0]);
  char byte = 0;
  const ssize_t got = ::read(ready[0], &byte, 1);  // end of file if the first run died
  ::close(ready[0]);
  if (got != 1) {
    ::close(resume[1]);
    wait_for(pid);
    FAIL() << "the first sweep did not reach its pause: " << read_text(dir_ / "bg.err");
  }
  const std::string command =
      "sweep " + kScenarioArg + " --param controller.gain=0.5:3:60 --no-plot --quiet --out L";
  const RunResult with_resume = slvs(command + " --resume");
  const RunResult without = slvs(command);
  ::close(resume[1]);  // the first run continues
  const int status = wait_for(pid);
  EXPECT_EQ(with_resume.exit_code, 2) << with_resume.err;
  EXPECT_NE(with_resume.err.find("is in use by another running process"), std::string::npos)
      << with_resume.err;
  EXPECT_EQ(without.exit_code, 2) << without.err;
  EXPECT_NE(without.err.find("is in use by another running process"), std::string::npos)
      << without.err;
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_text(dir_ / "bg.err");
  EXPECT_EQ(lines(read_text(dir_ / "L" / "sweep.csv")).size(), 61u);
  EXPECT_EQ(read_json("L/summary.json")["timing"]["computed"], 60);
  EXPECT_FALSE(fs::exists(dir_ / "L.partial"));
}

TEST_F(SweepCli, ResumeWithoutJournalStartsAfresh) {
  const RunResult r = slvs("sweep " + kScenarioArg +
                           " --param controller.gain=1:2:2 --resume --no-plot --quiet --out R");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines(read_text(dir_ / "R" / "sweep.csv")).size(), 3u);
  EXPECT_EQ(read_json("R/summary.json")["timing"]["resumed"], 0);
}

}  // namespace
