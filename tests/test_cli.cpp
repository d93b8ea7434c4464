// End-to-end tests of the slvs command-line tool (docs/cli.md): each test runs the built binary
// (SLVS_EXECUTABLE) through /bin/sh in a fresh temporary working directory.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <slvs/scenario/scenario_toml.hpp>

#include "cli_fixture.hpp"

namespace {

using nlohmann::json;

using namespace slvs::testing;
const std::string& kDefaultScenario = default_scenario_path();

class CliTest : public CliFixture {};

// ---------------------------------------------------------------------------------------------

TEST_F(CliTest, HelpExitsZero) {
  RunResult r = slvs("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* command : {"demo", "simulate", "features"})
    EXPECT_NE(r.out.find(command), std::string::npos) << command;
  for (const char* command : {"demo", "simulate", "features", "plot"}) {
    r = slvs(std::string(command) + " --help");
    EXPECT_EQ(r.exit_code, 0) << command;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << command;
    EXPECT_TRUE(r.err.empty()) << r.err;
  }
  r = slvs("simulate --help");
  for (const char* option : {"--scenario", "--out", "--set", "--planar", "--plot"})
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
}

TEST_F(CliTest, DemoWritesAllOutputs) {
  const RunResult r = slvs("demo --out D");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  expect_files("D", {"trajectory.csv", "summary.json", "plot.png", "scenario.toml"});
  expect_png(dir_ / "D" / "plot.png");
  EXPECT_NE(r.out.find("converged"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("D/"), std::string::npos) << r.out;
  const json summary = read_json("D/summary.json");
  for (const char* key : {"converged", "reason", "detail", "t_final", "final_error_norm",
                          "final_position", "final_rotation_deg", "final_tilt_deg", "final_depth",
                          "steps", "scenario", "feature_set", "plant", "mode"})
    EXPECT_TRUE(summary.contains(key)) << key;
  EXPECT_EQ(summary["scenario"], "default");
  EXPECT_EQ(summary["plant"], "full_pose");
  EXPECT_TRUE(summary["steps"].is_number_integer());
  EXPECT_EQ(summary["final_position"].size(), 3u);
  // The effective scenario is the embedded default one.
  const slvs::Scenario written = slvs::load_scenario_file(dir_ / "D" / "scenario.toml");
  EXPECT_EQ(written.name, "default");
  EXPECT_EQ(slvs::scenario_to_toml(written),
            slvs::scenario_to_toml(slvs::parse_scenario(slvs::default_scenario_toml())));
  EXPECT_TRUE(leftovers().empty());
}

// The reference study must converge within its own t_final.
TEST_F(CliTest, DemoDefaultScenarioConverges) {
  const RunResult r = slvs("demo --out D");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json summary = read_json("D/summary.json");
  EXPECT_EQ(summary["converged"], true) << summary.dump(2);
  EXPECT_EQ(summary["reason"], "converged");
}

TEST_F(CliTest, DemoDefaultOutputDirectory) {
  const RunResult r = slvs("demo --set simulation.t_final=0.2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(dir_ / "results" / "demo" / "summary.json"));
  expect_png(dir_ / "results" / "demo" / "plot.png");
}

TEST_F(CliTest, SimulateDiscreteCsv) {
  const RunResult r = slvs("simulate --scenario " + sh_quote(kDefaultScenario) +
                           " --set 'simulation.mode=\"discrete\"' --out sim");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_files("sim", {"trajectory.csv", "summary.json", "scenario.toml"});
  EXPECT_FALSE(fs::exists(dir_ / "sim" / "plot.png"));
  const json summary = read_json("sim/summary.json");
  EXPECT_EQ(summary["mode"], "discrete");
  EXPECT_EQ(summary["feature_set"], "decoupled");

  const auto rows = lines(read_text(dir_ / "sim" / "trajectory.csv"));
  ASSERT_GE(rows.size(), 2u);
  const std::vector<std::string> expected{
      "t",       "px",      "py",       "pz",     "rx",      "ry",      "rz",      "alpha",
      "beta",    "gamma",   "s_alpha",  "s_beta", "s_gamma", "e_alpha", "e_beta",  "e_gamma",
      "v_vx",    "v_vy",    "v_vz",     "v_wx",   "v_wy",    "v_wz",    "u1",      "v1",
      "u2",      "v2",      "u3",       "v3",     "u4",      "v4",      "status1", "status2",
      "status3", "status4", "tilt_deg", "depth"};
  EXPECT_EQ(split(rows[0]), expected);
  const std::size_t samples = rows.size() - 1;
  EXPECT_EQ(summary["samples"].get<std::size_t>(), samples);
  // Discrete mode: one sample per period, the last one where it stopped.
  EXPECT_EQ(summary["steps"].get<long>() + 1, long(samples));
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto cells = split(rows[i]);
    ASSERT_EQ(cells.size(), expected.size()) << "row " << i;
    EXPECT_EQ(cells[30], "visible");
  }
  // 17 significant digits: the period 0.04 is written exactly.
  EXPECT_EQ(split(rows[2])[0], "0.040000000000000001");
  EXPECT_EQ(split(rows[1])[3], "-1");  // initial pz

  // scenario.toml is the effective scenario, overrides included.
  const slvs::Scenario written = slvs::load_scenario_file(dir_ / "sim" / "scenario.toml");
  EXPECT_EQ(written.simulation.mode, slvs::SimulationMode::kDiscrete);
  EXPECT_TRUE(leftovers().empty());
}

TEST_F(CliTest, SimulateDefaultOutputDirectoryIsScenarioName) {
  const RunResult r = slvs("simulate --scenario " + sh_quote(kDefaultScenario) +
                           " --set simulation.t_final=0.2 --set 'name=\"my study/1\"'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(dir_ / "results" / "my_study_1" / "summary.json"));
}

TEST_F(CliTest, SimulatePlanarHasNoPose) {
  const RunResult r =
      slvs("simulate --planar --plot --scenario " + sh_quote(kDefaultScenario) + " --out planar");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json summary = read_json("planar/summary.json");
  EXPECT_EQ(summary["plant"], "planar");
  EXPECT_TRUE(summary["final_position"].is_null());
  EXPECT_TRUE(summary["final_rotation_deg"].is_null());
  const auto rows = lines(read_text(dir_ / "planar" / "trajectory.csv"));
  ASSERT_GE(rows.size(), 2u);
  const auto cells = split(rows[1]);
  for (int c = 1; c <= 6; ++c) EXPECT_EQ(cells[c], "") << c;
  EXPECT_NE(cells[9], "");  // gamma
  expect_png(dir_ / "planar" / "plot.png");
}

TEST_F(CliTest, SpotLostIsAnOutcomeNotAnError) {
  const RunResult r =
      slvs("simulate --scenario " + sh_quote(kDefaultScenario) +
           " --set controller.gain=50 --set 'simulation.mode=\"discrete\"' --out lost");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("spot_lost"), std::string::npos) << r.out;
  const json summary = read_json("lost/summary.json");
  EXPECT_EQ(summary["converged"], false);
  EXPECT_EQ(summary["reason"], "spot_lost");
  EXPECT_NE(summary["detail"].get<std::string>().find("spot"), std::string::npos);
  EXPECT_TRUE(summary["final_error_norm"].is_null());  // no features at the last sample
  const auto rows = lines(read_text(dir_ / "lost" / "trajectory.csv"));
  EXPECT_EQ(rows.size() - 1, summary["samples"].get<std::size_t>());
  const auto last = split(rows.back());
  EXPECT_EQ(last[10], "");  // s_alpha: not measurable
}

TEST_F(CliTest, FeaturesJson) {
  const RunResult r = slvs("features --scenario " + sh_quote(kDefaultScenario));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  const std::size_t dim = j["feature_names"].size();
  ASSERT_EQ(dim, 3u);
  EXPECT_EQ(j["dimension"], 3);
  EXPECT_TRUE(j["dimension"].is_number_integer());
  for (const char* key : {"s", "s_star", "e"}) EXPECT_EQ(j[key].size(), dim) << key;
  for (const char* key : {"L", "L_hat"}) {
    ASSERT_EQ(j[key].size(), dim) << key;
    for (const auto& row : j[key]) {
      ASSERT_EQ(row.size(), 6u) << key;
      for (const auto& x : row) EXPECT_TRUE(x.is_number()) << key;
    }
  }
  ASSERT_EQ(j["spots_px"].size(), 4u);
  for (const auto& px : j["spots_px"]) EXPECT_EQ(px.size(), 2u);
  for (const auto& st : j["spot_status"]) EXPECT_EQ(st, "visible");
  // e = s - s*, exactly as printed (round-trip doubles).
  for (std::size_t i = 0; i < dim; ++i)
    EXPECT_EQ(j["e"][i].get<double>(), j["s"][i].get<double>() - j["s_star"][i].get<double>());
}

TEST_F(CliTest, FeaturesOfPointsSet) {
  const RunResult r = slvs("features --scenario " + sh_quote(kDefaultScenario) +
                           " --set 'task.features=\"points\"'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["feature_names"].size(), 8u);
  EXPECT_EQ(j["L"].size(), 8u);
  EXPECT_EQ(j["L"][0].size(), 6u);
}

// ---------------------------------------------------------------------------------------------
// Errors: exit 2, one stderr line, no outputs.

struct BadCase {
  const char* name;
  std::string args;      // after "slvs"; --out out is appended for output commands
  std::string expected;  // substring of the error line
  std::string env = "";
  bool with_out = true;
};

// An explicit sensor of four lasers: three along the optical axis from (0.1, 0, 0), (0, 0.1, 0)
// and (-0.1, 0, 0), the fourth from `origin` along `direction` (TOML arrays' contents).
std::string four_lasers_toml(const std::string& origin, const std::string& direction) {
  std::string toml = "[sensor]\nlayout = \"explicit\"\n";
  const auto laser = [&](const std::string& o, const std::string& d) {
    toml += "[[sensor.laser]]\norigin = [" + o + "]\ndirection = [" + d + "]\n";
  };
  for (const char* o : {"0.1, 0.0, 0.0", "0.0, 0.1, 0.0", "-0.1, 0.0, 0.0"})
    laser(o, "0.0, 0.0, 1.0");
  laser(origin, direction);
  return toml;
}

// The fourth laser is parallel to the plane.
const std::string kParallelLaser = "name = \"parallel\"\n" +
                                   four_lasers_toml("0.0, -0.1, 0.0", "1.0, 0.0, 0.0") +
                                   "[task]\nfeatures = \"points\"\n";

// The camera inside a sphere; the fourth laser points backwards and hits the wall behind it.
const std::string kBehindCamera =
    "name = \"behind\"\n" + four_lasers_toml("0.0, -0.1, -0.1", "0.0, 0.0, -1.0") + R"([surface]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 2.0
[task]
features = "points"
initial_position = [0.0, 0.0, 0.0]
initial_rotation_deg = [0.0, 0.0, 0.0]
)";

TEST_F(CliTest, BadInputsFailCleanly) {
  write_text(dir_ / "malformed.toml", "[camera\nfx = 800.0\n");
  write_text(dir_ / "parallel.toml", kParallelLaser);
  write_text(dir_ / "behind.toml", kBehindCamera);
  write_text(dir_ / "no_matplotlib.sh", "#!/bin/sh\nexec /usr/bin/python3 -S \"$@\"\n");
  fs::permissions(dir_ / "no_matplotlib.sh", fs::perms::owner_all);
  const std::string sim = "simulate --scenario " + sh_quote(kDefaultScenario);
  const std::vector<BadCase> cases{
      {"missing scenario file", "simulate --scenario missing.toml", "missing.toml"},
      {"malformed TOML", "simulate --scenario malformed.toml", "malformed.toml:"},
      {"negative focal length", sim + " --set camera.fx=-1", "camera.fx"},
      {"NaN", sim + " --set task.desired_depth=nan", "task.desired_depth"},
      {"unknown key", sim + " --set camera.focal=800", "camera.focal"},
      {"unknown feature set", sim + " --set 'task.features=\"nope\"'", "task.features"},
      {"unquoted string override", sim + " --set task.features=points", "task.features"},
      {"spots out of the image at the start",
       sim + " --set 'task.initial_position=[0.05,-0.03,-0.2]'",
       "task.initial_position: at the initial pose, spot"},
      {"laser parallel to the surface", "simulate --scenario parallel.toml", "parallel_to_surface"},
      {"spot behind the camera", "simulate --scenario behind.toml", "behind_camera"},
      {"bad --set syntax", sim + " --set novalue", "override"},
      {"planar plant on a sphere",
       "simulate --planar --scenario " +
           sh_quote(std::string(SLVS_SOURCE_DIR) + "/scenarios/sphere_points.toml"),
       "simulation: the reduced planar model needs laser features on a plane"},
      {"missing --scenario", "simulate", "--scenario"},
      {"unknown option", sim + " --bogus", "--bogus"},
      {"unknown command", "bogus", "bogus", "", false},
      {"demo with a bad override", "demo --set camera.fx=0", "camera.fx"},
      {"features of a bad scenario", "features --scenario malformed.toml", "malformed.toml:", "",
       false},
      {"features, spot lost at the start",
       "features --scenario " + sh_quote(kDefaultScenario) +
           " --set 'task.initial_position=[0.05,-0.03,-0.2]'",
       "task.initial_position: at the initial pose, spot", "", false},
      // Plot failures happen after the outputs are staged: nothing may remain.
      {"interpreter not found", "demo", "plot: cannot run /nonexistent/python3",
       "SLVS_PYTHON=/nonexistent/python3"},
      {"matplotlib missing", "demo", "cannot import matplotlib; apt-get install python3-matplotlib",
       "SLVS_PYTHON=./no_matplotlib.sh"},
      {"plot script fails", sim + " --plot", "plot: /bin/false failed", "SLVS_PYTHON=/bin/false"},
      {"output directory is the current one", sim + " --out .", "current directory", "", false},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    const RunResult r = slvs(c.args + (c.with_out ? " --out out/nested" : ""), c.env);
    expect_error_line(r, c.expected);
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << "created parents must be removed";
    EXPECT_FALSE(fs::exists(dir_ / "results"));
    EXPECT_TRUE(leftovers().empty());
  }
  EXPECT_TRUE(fs::exists(dir_ / "malformed.toml"));  // --out . refused before touching anything
}

// An slvs output directory (tests/test_output_safety.cpp: what else is refused) keeps its old
// contents when a run fails, before or after staging, and is replaced as a whole on success.
TEST_F(CliTest, ExistingOutputReplacedOnlyOnSuccess) {
  const std::string sim =
      "simulate --scenario " + sh_quote(kDefaultScenario) + " --set simulation.t_final=0.5";
  ASSERT_EQ(slvs(sim + " --set 'task.initial_rotation_deg=[5,0,0]' --plot --out out").exit_code, 0);
  const std::string old_csv = read_text(dir_ / "out" / "trajectory.csv");
  const std::string old_png = read_text(dir_ / "out" / "plot.png");

  // Fails before staging.
  RunResult r = slvs(sim + " --set camera.fx=-1 --out out");
  EXPECT_EQ(r.exit_code, 2);
  // Fails after staging (plot).
  r = slvs(sim + " --plot --out out", "SLVS_PYTHON=/bin/false");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(read_text(dir_ / "out" / "trajectory.csv"), old_csv);
  EXPECT_EQ(read_text(dir_ / "out" / "plot.png"), old_png);
  EXPECT_TRUE(leftovers().empty());

  r = slvs(sim + " --out out/");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(read_text(dir_ / "out" / "trajectory.csv"), old_csv);
  EXPECT_FALSE(fs::exists(dir_ / "out" / "plot.png"));  // the old outputs went as a whole
  EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / "summary.json"));
  EXPECT_TRUE(leftovers().empty());
}

TEST_F(CliTest, OutputPathThatIsAFileIsAnError) {
  write_text(dir_ / "file", "x");
  const RunResult r = slvs("demo --out file");
  expect_error_line(r, "not a directory");
  EXPECT_EQ(read_text(dir_ / "file"), "x");
  EXPECT_TRUE(leftovers().empty());
}

TEST_F(CliTest, PlotCommandRewritesPlot) {
  RunResult r = slvs("simulate --scenario " + sh_quote(kDefaultScenario) + " --out sim");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "sim" / "plot.png"));
  r = slvs("plot sim");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_png(dir_ / "sim" / "plot.png");
  EXPECT_TRUE(leftovers().empty());
  r = slvs("plot nowhere");
  expect_error_line(r, "trajectory.csv");
}

TEST_F(CliTest, EmbeddedPlotScriptMatchesSource) {
  // The embedded script is apps/plot_trajectory.py with its line `from plot_common import ...`
  // replaced by apps/plot_common.py (slvs_embed_text INLINE), byte for byte.
  const RunResult r = slvs("plot --print-script");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path apps = fs::path(SLVS_SOURCE_DIR) / "apps";
  std::string expected = read_text(apps / "plot_trajectory.py");
  const std::string module = read_text(apps / "plot_common.py");
  ASSERT_FALSE(module.empty());
  const auto at = expected.find("\nfrom plot_common import ");
  ASSERT_NE(at, std::string::npos) << "apps/plot_trajectory.py does not import plot_common";
  const auto end = expected.find('\n', at + 1);
  ASSERT_NE(end, std::string::npos);
  expected.replace(at + 1, end - at, module);
  EXPECT_TRUE(r.out == expected) << "the embedded script (cmake/SlvsEmbedText.cmake) differs from "
                                    "apps/plot_trajectory.py with apps/plot_common.py inlined";
}

}  // namespace
