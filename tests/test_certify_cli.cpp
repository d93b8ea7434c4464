// slvs certify and slvs check-certificate from the command line (apps/cmd_certify.cpp): bad
// input is one line naming the option, exit 2, nothing written; a certificate passes the
// independent checker, and tampering with a box or with the level makes it fail.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_fixture.hpp"

namespace {

using namespace slvs::testing;

class CertifyCli : public CliFixture {};

const std::string kScenario = "--scenario " + sh_quote(default_scenario_path());

TEST_F(CertifyCli, BadInputIsOneLineExitTwoAndWritesNothing) {
  struct Case {
    std::string args, names;
  };
  const Case cases[] = {
      {"--param errors.fx_scale=0.9", "--param"},
      {"--param errors.fx_scale=1.1:0.9", "--param"},
      {"--param errors.fx_scale=0.9:1.1:5", "--param"},
      {"--param errors.k1=0:1", "errors.k1"},
      {"--param errors.fx_scale=0.99:1.01 --lyapunov cubic", "--lyapunov"},
      {"--param errors.fx_scale=0.99:1.01 --budget -1", "--budget"},
      {"--param errors.fx_scale=0.99:1.01 --max-boxes -5", "--max-boxes"},
      {"--param errors.fx_scale=0.99:1.01 --max-boxes 100 --budget 5", "--max-boxes"},
      {"--param errors.fx_scale=0.99:1.01 --set 'simulation.mode=\"discrete\"'", "simulation.mode"},
      {"--param errors.fx_scale=0.99:1.01 --threads -2", "--threads"},
      {"--param errors.fx_scale=0.99:1.01 --level 0", "--level"},
      {"", "--param"},
      {"--param errors.fx_scale=0.99:1.01 --cell-fraction 0.5", "--cell-fraction"},
      {"--param errors.fx_scale=0.99:1.01 --cells 0", "--cells"},
      {"--param errors.fx_scale=0.99:1.01 --cells 4 --cell-fraction 1.5", "--cell-fraction"},
      {"--param errors.fx_scale=0.99:1.01 --cells 4 --level 0.001", "--level"},
      {"--param errors.fx_scale=0.99:1.01 --cells 2 --cell-grid 2", "--cells"},
  };
  for (const Case& c : cases) {
    const RunResult r =
        slvs("certify " + kScenario + " " + c.args + " --out out --no-plot --quiet");
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << c.args;
  }
  const RunResult missing = slvs("check-certificate nowhere.json");
  EXPECT_EQ(missing.exit_code, 2) << missing.err;
  EXPECT_NE(missing.err.find("nowhere.json"), std::string::npos) << missing.err;
  std::ofstream(dir_ / "bad.json") << "{\"format\": \"other\"}";
  const RunResult bad = slvs("check-certificate bad.json");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("format"), std::string::npos) << bad.err;
}

TEST_F(CertifyCli, CertificatePassesTheCheckerAndTamperingFails) {
  const RunResult r = slvs("certify " + kScenario +
                           " --param errors.fx_scale=0.999:1.001 --level 0.0005 --max-boxes 200000 "
                           "--out cert --no-plot --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("certified"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("counterexample"), std::string::npos) << r.out;
  const fs::path file = dir_ / "cert" / "certificate.json";
  ASSERT_TRUE(fs::exists(file));
  const nlohmann::json cert = nlohmann::json::parse(read_text(file));
  EXPECT_EQ(cert["verdict"], "certified");
  EXPECT_EQ(cert["level"].get<double>(), 0.0005);
  EXPECT_TRUE(cert["counterexamples"].is_array());
  EXPECT_EQ(cert["stats"]["work_budget"].get<long>(), 200000);
  // The run's seconds and threads are in run.json, not in the certificate.
  EXPECT_FALSE(cert["stats"].contains("seconds_total"));
  EXPECT_TRUE(read_json("cert/run.json")["seconds_total"].is_number());

  const RunResult ok = slvs("check-certificate cert/certificate.json --quiet");
  EXPECT_EQ(ok.exit_code, 0) << ok.out << ok.err;

  // A larger level: the outside boxes no longer lie outside {V <= c}.
  nlohmann::json level = cert;
  level["level"] = 4 * cert["level"].get<double>();
  std::ofstream(dir_ / "level.json") << level.dump();
  const RunResult bad_level = slvs("check-certificate level.json --first-failure --quiet");
  EXPECT_EQ(bad_level.exit_code, 1) << bad_level.out;

  // A larger eps: {V <= eps} no longer lies in the local root H.
  nlohmann::json eps = cert;
  eps["eps"] = 4 * cert["eps"].get<double>();
  std::ofstream(dir_ / "eps.json") << eps.dump();
  const RunResult bad_eps = slvs("check-certificate eps.json --first-failure --quiet");
  EXPECT_EQ(bad_eps.exit_code, 1) << bad_eps.out;

  // A box moved: no longer the tree's leaf.
  nlohmann::json box = cert;
  auto& b = box["shell"]["boxes"][0];
  b[2][0] = b[2][0].get<double>() + 1e-3;
  std::ofstream(dir_ / "box.json") << box.dump();
  const RunResult bad_box = slvs("check-certificate box.json --first-failure --quiet");
  EXPECT_EQ(bad_box.exit_code, 1) << bad_box.out;

  // A verdict changed: an outside leaf claimed to decrease (a boundary leaf).
  nlohmann::json verdict = cert;
  for (auto& node : verdict["shell"]["tree"])
    if (node.is_string() && node == "outside") {
      node = "decrease";
      break;
    }
  for (auto& leaf : verdict["shell"]["boxes"])
    if (leaf[0] == "outside") {
      leaf[0] = "decrease";
      break;
    }
  std::ofstream(dir_ / "verdict.json") << verdict.dump();
  const RunResult bad_verdict = slvs("check-certificate verdict.json --first-failure --quiet");
  EXPECT_EQ(bad_verdict.exit_code, 1) << bad_verdict.out;
}

// --cells: two cells of fx_scale, each with its own P at 2 % of its own bound; the cell
// certificate passes the checker, the plot and the basin coverage are written, and a cell's box
// edited fails it.
TEST_F(CertifyCli, CellCertificatePassesTheChecker) {
  const RunResult r = slvs("certify " + kScenario +
                           " --param errors.fx_scale=0.998:1.002 --cells 2 --cell-grid 1 "
                           "--cell-fraction 0.02 --max-boxes 40000 --slice-points 5 --out cells "
                           "--quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("cell 1:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("basin:"), std::string::npos) << r.out;
  expect_files("cells", {"certificate.json", "run.json", "scenario.toml", "basin_slices.csv"});
  const nlohmann::json cert = read_json("cells/certificate.json");
  EXPECT_EQ(cert["format"], "slvs-cell-certificate-1");
  ASSERT_EQ(cert["cells"].size(), 2u);
  EXPECT_EQ(cert["cell_tree"][0][0].get<int>(), 0);
  EXPECT_EQ(cert["cell_tree"][0][1].get<double>(), 1.0);
  const nlohmann::json run = read_json("cells/run.json");
  EXPECT_GT(run["basin"]["converged"].get<long>(), 0);
  EXPECT_LE(run["basin"]["covered_by_every_cell"].get<long>(),
            run["basin"]["covered_by_centre_cell"].get<long>());

  const RunResult ok = slvs("check-certificate cells/certificate.json --quiet");
  EXPECT_EQ(ok.exit_code, 0) << ok.out << ok.err;
  EXPECT_NE(ok.out.find("cells"), std::string::npos) << ok.out;

  nlohmann::json edited = cert;
  edited["cells"][1]["parameters"][0]["upper"] = 1.01;
  std::ofstream(dir_ / "edited.json") << edited.dump();
  const RunResult bad = slvs("check-certificate edited.json --first-failure --quiet");
  EXPECT_EQ(bad.exit_code, 1) << bad.out;
  EXPECT_NE(bad.out.find("cell 1"), std::string::npos) << bad.out;
}

// Certificates over wide parameter boxes pass the checker: one proved by the shell (dV/dt < 0
// leaves over the whole +-2.5 %, +-2.5 px box) and one by the local check over parameter cells
// (+-5 %, +-5 px: about 50 cells, 10k local leaves). Both were false alarms of the checker's
// mean-value forms; its Taylor models over MPFI prove them.
TEST_F(CertifyCli, WideParameterBoxCertificatesPassTheChecker) {
  for (const std::string s : {"0.025", "0.05"}) {
    const std::string px = s == "0.025" ? "2.5" : "5";
    const std::string lo = s == "0.025" ? "0.975" : "0.95", hi = s == "0.025" ? "1.025" : "1.05";
    const RunResult r =
        slvs("certify " + kScenario +
             " --set 'task.features=\"decoupled\"' --param errors.fx_scale=" + lo + ":" + hi +
             " --param errors.fy_scale=" + lo + ":" + hi + " --param errors.u0_offset=-" + px +
             ":" + px + " --param errors.v0_offset=-" + px + ":" + px +
             " --level 0.001 --max-boxes 5000000 --out cert" + s + " --no-plot --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    const nlohmann::json cert = read_json(fs::path("cert" + s) / "certificate.json");
    ASSERT_EQ(cert["verdict"], "certified") << s;
    if (s == "0.025") {
      EXPECT_GT(cert["shell"]["boxes"].size(), 1000u);  // proved by the shell
    } else {
      EXPECT_GT(cert["stats"]["parameter_cells"].get<int>(), 10);  // over parameter cells
      EXPECT_GT(cert["local"]["boxes"].size(), 1000u);
    }
    const RunResult ok = slvs("check-certificate cert" + s + "/certificate.json --quiet");
    EXPECT_EQ(ok.exit_code, 0) << s << "\n" << ok.out << ok.err;
  }
}

// A work budget makes the certificate a function of the inputs: the same command at 1 and 2
// threads writes the same certificate.json, byte for byte (the ladder, cut by the budget).
TEST_F(CertifyCli, WorkBudgetCertificatesAreTheSameAtAnyThreadCount) {
  std::string texts[2];
  for (int t = 1; t <= 2; ++t) {
    const std::string out = "w" + std::to_string(t);
    const RunResult r =
        slvs("certify " + kScenario +
             " --set 'task.features=\"decoupled\"' --param errors.fx_scale=0.99:1.01"
             " --param errors.u0_offset=-1:1 --max-boxes 30000 --threads " +
             std::to_string(t) + " --out " + out + " --no-plot --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    texts[t - 1] = read_text(dir_ / out / "certificate.json");
    EXPECT_EQ(read_json(fs::path(out) / "run.json")["threads"].get<int>(), t);
  }
  EXPECT_EQ(texts[0], texts[1]);
  EXPECT_NE(texts[0].find("\"work_budget\": 30000"), std::string::npos);
}

// Known answers through the command line: the cubic x' = -x + x^3 certified at 0.9 and Parrilo's
// example at its largest level pass check-certificate; the cubic refused at 1 (a counterexample).
TEST_F(CertifyCli, KnownAnswersThroughTheChecker) {
  const fs::path fields = fs::path(SLVS_SOURCE_DIR) / "scenarios" / "fields";
  RunResult r = slvs("certify-field --field " + sh_quote((fields / "cubic.json").string()) +
                     " --level 0.9 --max-boxes 100000 --out cubic --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  r = slvs("check-certificate cubic/certificate.json --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("polynomial"), std::string::npos) << r.out;
  r = slvs("certify-field --field " + sh_quote((fields / "cubic.json").string()) +
           " --level 1.0 --max-boxes 100000 --out cubic1 --quiet");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  r = slvs("certify-field --field " + sh_quote((fields / "parrilo.json").string()) +
           " --max-boxes 400000 --out parrilo --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const nlohmann::json cert = read_json("parrilo/certificate.json");
  EXPECT_GE(cert["level"].get<double>(), 0.98 * 2.66673 * 2.66673);
  r = slvs("check-certificate parrilo/certificate.json --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  // A malformed field file: one line naming the field, exit 2, nothing written.
  std::ofstream(dir_ / "bad_field.json")
      << R"({"system": {"kind": "polynomial", "states": 1, "field": [[{"coefficient": 1, "exponents": [-1]}]]}})";
  r = slvs("certify-field --field bad_field.json --out bad --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("exponents"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

}  // namespace
