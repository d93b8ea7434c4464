// Cell-wise certificates (verify/certify_cells.hpp) and their checker (checker/check_cells.hpp):
// a box cut into cells, each certified with its own P at a fraction of its own falsification
// bound; the checker accepts the genuine certificate and rejects every edit of the cells' boxes,
// order, count, scenario or verdict. Every certificate is made with a work budget
// (deterministic).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <string>

#include <slvs/checker/check_certificate.hpp>
#include <slvs/parallel/analysis_error.hpp>
#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/verify/certify_cells.hpp>

#include "checker_verdict.hpp"
#include "scenario_builders.hpp"

namespace slvs {
namespace {

using json = nlohmann::json;

// fx_scale in [0.998, 1.002], u0 in [-0.2, 0.2] px, cut into 2 x 2 cells by the initial grid;
// each certified at 2 % of its bound (a small level, so that the checker is quick).
CellCertifyOptions two_by_two() {
  CellCertifyOptions o;
  o.fraction = 0.02;
  o.max_cells = 8;
  o.initial_depth = 2;
  o.servo.certify.work_budget = 40'000;
  return o;
}
const std::vector<ServoParameterRange> kBox = {{ServoParameter::kFxScale, 0.998, 1.002},
                                               {ServoParameter::kU0Offset, -0.2, 0.2}};

// The certificate the tests examine, made once.
const CellsCertificate& certificate() {
  static const CellsCertificate c =
      certify_servo_cells(testing::decoupled_taught_scenario(), kBox, two_by_two());
  return c;
}
const json& certificate_document() {
  static const json j = json::parse(cells_certificate_json(certificate()));
  return j;
}

TEST(CellCertificate, EachCellAtItsFractionWithItsOwnP) {
  ASSERT_EQ(certificate().verdict, CertifyVerdict::kCertified) << certificate().detail;
  ASSERT_EQ(certificate().cells.size(), 4u);
  // The tree: fx split at 1, then u0 at 0 in each half; the leaves in preorder.
  ASSERT_EQ(certificate().tree.size(), 7u);
  EXPECT_EQ(certificate().tree[0].split_dim, 0);
  EXPECT_DOUBLE_EQ(certificate().tree[0].split_value, 1.0);
  EXPECT_EQ(certificate().tree[1].split_dim, 1);
  EXPECT_DOUBLE_EQ(certificate().tree[1].split_value, 0.0);
  EXPECT_DOUBLE_EQ(certificate().cells[0].parameters[0].upper, 1.0);
  EXPECT_DOUBLE_EQ(certificate().cells[0].parameters[1].upper, 0.0);
  EXPECT_DOUBLE_EQ(certificate().cells[3].parameters[0].lower, 1.0);
  EXPECT_DOUBLE_EQ(certificate().cells[3].parameters[1].lower, 0.0);
  for (const ServoCertificate& c : certificate().cells) {
    EXPECT_EQ(c.result.verdict, CertifyVerdict::kCertified) << c.result.detail;
    // The level is the fraction of the cell's own bound (to rounding).
    EXPECT_NEAR(level_fraction_of(c), 0.02, 1e-12);
    EXPECT_GT(c.result.falsification_bound, 0.02);  // about 0.035 here (a spot at the border)
  }
  // Different cells, different candidates: P follows each cell's linearisations.
  EXPECT_GT((certificate().cells[0].candidate.P - certificate().cells[3].candidate.P).norm(),
            1e-6 * certificate().cells[0].candidate.P.norm());
  EXPECT_EQ(centre_cell(certificate()),
            0u);  // the centre (1, 0) lies in the first cell (closed boxes)
  const json& summary = (certificate_document())["summary"];
  EXPECT_NEAR(summary["min_fraction"].get<double>(), 0.02, 1e-12);
  const double common = summary["common_volume_fraction"].get<double>();
  EXPECT_GT(common, 0.0);
  EXPECT_LE(common, 1.0);
}

TEST(CellCertificate, GenuineCertificatePassesTheChecker) {
  const CheckResult r = check_certificate(certificate_document().dump(), CheckOptions{});
  EXPECT_TRUE(r.ok) << (r.failures.empty() ? "" : r.failures[0]);
  EXPECT_EQ(r.system, "cells");
  EXPECT_GT(r.local_leaves, 0);
  EXPECT_GT(r.samples, 0);
}

TEST(CellCertificate, EditedCellsAreRejected) {
  struct Case {
    const char* name;
    std::function<void(json&)> edit;
  };
  const Case cases[] = {
      {"verdict", [](json& j) { j["verdict"] = "failed"; }},
      {"a cell's box widened", [](json& j) { j["cells"][0]["parameters"][0]["lower"] = 0.98; }},
      {"the top box widened", [](json& j) { j["parameters"][0]["lower"] = 0.98; }},
      {"two cells swapped", [](json& j) { std::swap(j["cells"][0], j["cells"][1]); }},
      {"a cell deleted", [](json& j) { j["cells"].erase(3); }},
      {"a cell repeated for another", [](json& j) { j["cells"][3] = j["cells"][2]; }},
      {"a split moved", [](json& j) { j["cell_tree"][0][1] = 1.001; }},
      {"a split on another parameter", [](json& j) { j["cell_tree"][0][0] = 1; }},
      {"the tree cut to one cell",
       [](json& j) {
         j["cell_tree"] = json::array({"cell"});
         j["cells"] = json::array({j["cells"][0]});
       }},
      {"a leaf misnamed", [](json& j) { j["cell_tree"][2] = "decrease"; }},
      {"a node added", [](json& j) { j["cell_tree"].push_back("cell"); }},
      {"a cell's scenario edited",
       [](json& j) {
         Scenario s = parse_scenario(j["cells"][1]["scenario_toml"].get<std::string>());
         s.controller.gain = 2.0 * s.controller.gain;
         j["cells"][1]["scenario_toml"] = scenario_to_toml(s);
       }},
      {"every scenario edited (a sphere)",
       [](json& j) {
         Scenario s = parse_scenario(j["scenario_toml"].get<std::string>());
         s.surface.type = SurfaceType::kSphere;
         const std::string t = scenario_to_toml(s);
         j["scenario_toml"] = t;
         for (auto& c : j["cells"]) c["scenario_toml"] = t;
       }},
      {"a cell's level tripled",
       [](json& j) {
         j["cells"][0]["level"] = 3.0 * j["cells"][0]["falsification_bound"].get<double>();
       }},
      {"a cell's P scaled",
       [](json& j) {
         for (auto& row : j["cells"][0]["candidate"]["P"])
           for (auto& v : row) v = 0.25 * v.get<double>();
       }},
  };
  std::string why;
  ASSERT_TRUE(testing::checker_accepts(certificate_document(), why))
      << why;  // so that each rejection below can fail
  for (const Case& c : cases) {
    json forged = certificate_document();
    c.edit(forged);
    EXPECT_FALSE(testing::checker_accepts(forged, why)) << c.name;
    if (std::getenv("SLVS_TEST_VERBOSE")) std::printf("%s: %s\n", c.name, why.c_str());
  }
  // A number the proof does not read, made infinite in the text.
  std::string text = certificate_document().dump();
  const std::size_t at = text.find("\"min_fraction\":");
  ASSERT_NE(at, std::string::npos);
  const std::size_t end = text.find_first_of(",}", at);
  text.replace(at, end - at, "\"min_fraction\":1e999");
  CheckOptions o;
  o.stop_at_first_failure = true;
  EXPECT_THROW(check_certificate(text, o), std::runtime_error);
}

// The cells of a generation are certified one per thread; the certificate is the same, byte for
// byte, at any thread count (work budgets).
TEST(CellCertifyThreads, SameCertificateOnOneAndTwoThreads) {
  CellCertifyOptions one = two_by_two(), two = two_by_two();
  one.servo.certify.threads = 1;
  two.servo.certify.threads = 2;
  const Scenario s = testing::decoupled_taught_scenario();
  const std::string a = cells_certificate_json(certify_servo_cells(s, kBox, one));
  const std::string b = cells_certificate_json(certify_servo_cells(s, kBox, two));
  EXPECT_EQ(a, b);
  EXPECT_NE(a.find("\"verdict\": \"certified\""), std::string::npos);
}

TEST(CellCertifyOptions, BadOptionsNameTheOption) {
  const Scenario s = testing::decoupled_taught_scenario();
  auto message = [&](CellCertifyOptions o) -> std::string {
    try {
      certify_servo_cells(s, kBox, o);
    } catch (const AnalysisError& e) {
      return e.what();
    }
    return "";
  };
  CellCertifyOptions o = two_by_two();
  o.fraction = 0.0;
  EXPECT_NE(message(o).find("--cell-fraction"), std::string::npos);
  o = two_by_two();
  o.servo.certify.level = 0.001;
  EXPECT_NE(message(o).find("--level"), std::string::npos);
  o = two_by_two();
  o.max_cells = 2;  // fewer than the 2 x 2 grid
  EXPECT_NE(message(o).find("--cells"), std::string::npos);
  o = two_by_two();
  o.servo.kind = CandidateKind::kError;
  EXPECT_NE(message(o).find("quadratic"), std::string::npos);
}

}  // namespace
}  // namespace slvs
