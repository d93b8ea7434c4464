// The typed records of sweep and basin (analysis/point_cells.hpp): a record written as cells and
// read back is the same record and the same text; rows that were not written by slvs are refused
// with the cell named; the counts taken from the typed records equal a tally of the CSV text.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <slvs/analysis/basin.hpp>
#include <slvs/analysis/sweep.hpp>
#include <slvs/io/csv.hpp>
#include <slvs/scenario/scenario_toml.hpp>

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

slvs::Scenario default_scenario() {
  return slvs::parse_scenario(slvs::default_scenario_toml(), {}, "default.toml");
}

// Every data row of a CSV document (header dropped).
std::vector<std::string> data_rows(const std::string& csv) {
  std::vector<std::string> rows;
  std::size_t start = csv.find('\n') + 1;
  while (start < csv.size()) {
    const std::size_t end = csv.find('\n', start);
    rows.push_back(csv.substr(start, end - start));
    start = end + 1;
  }
  return rows;
}

// The reference for the typed counts: each value of the named columns counted over the text of
// the rows, as the results were tallied before they held typed points.
std::map<std::string, std::map<std::string, std::size_t>> tally_columns(
    const std::vector<std::string>& rows, const std::vector<std::string>& columns,
    const std::vector<std::string>& names) {
  std::map<std::string, std::map<std::string, std::size_t>> counts;
  for (const std::string& name : names) {
    const std::size_t column =
        std::size_t(std::find(columns.begin(), columns.end(), name) - columns.begin());
    for (const std::string& row : rows) ++counts[name][slvs::csv_split(row).at(column)];
  }
  return counts;
}

std::vector<slvs::SweepRecord> sweep_records() {
  std::vector<slvs::SweepRecord> out;
  slvs::SweepRecord ok;
  ok.index = 7;
  ok.values = {0.1 + 0.2, -1e-300};
  ok.outcome = slvs::SweepOutcome::kOk;
  ok.eq_kind = slvs::EquilibriumKind::kConverged;
  ok.eq_tilt_deg = 1.0 / 3.0;
  ok.eq_depth = 0.6;
  ok.eq_tilt_error_deg = -2.5e-17;
  ok.eq_depth_error = kNaN;
  ok.eq_error_norm = kInf;
  ok.stability = slvs::StabilityVerdict::kStable;
  ok.stability_max_real = -0.5;
  ok.lhat_l_min_real = 0.999999999999;
  ok.simulation.reason = slvs::StopReason::kConverged;
  ok.simulation.detail = "a detail, with \"quotes\" and a comma";
  ok.simulation.converged = true;
  ok.simulation.t_final = 4.25;
  ok.simulation.final_tilt_deg = -kInf;
  ok.simulation.final_depth = 0.6000000000000001;
  ok.simulation.final_error_norm = 3e-9;
  out.push_back(ok);
  slvs::SweepRecord no_equilibrium = ok;  // optional cells empty
  no_equilibrium.eq_kind = slvs::EquilibriumKind::kNotFound;
  no_equilibrium.eq_tilt_deg = no_equilibrium.eq_depth = no_equilibrium.eq_tilt_error_deg =
      no_equilibrium.eq_depth_error = no_equilibrium.eq_error_norm = std::nullopt;
  no_equilibrium.stability = slvs::StabilityVerdict::kNoEquilibrium;
  no_equilibrium.stability_max_real = no_equilibrium.lhat_l_min_real = std::nullopt;
  no_equilibrium.simulation.reason = slvs::StopReason::kSpotLost;
  no_equilibrium.simulation.converged = false;
  out.push_back(no_equilibrium);
  slvs::SweepRecord invalid;
  invalid.index = 0;
  invalid.values = {2.0, 3.0};
  invalid.outcome = slvs::SweepOutcome::kInvalid;
  invalid.message = "camera.width: must be an integer, got 300.5";
  out.push_back(invalid);
  return out;
}

void expect_same(const slvs::SweepRecord& a, const slvs::SweepRecord& b) {
  EXPECT_EQ(a.index, b.index);
  ASSERT_EQ(a.values.size(), b.values.size());
  for (std::size_t k = 0; k < a.values.size(); ++k) EXPECT_EQ(a.values[k], b.values[k]);
  EXPECT_EQ(a.outcome, b.outcome);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.eq_kind, b.eq_kind);
  EXPECT_EQ(a.stability, b.stability);
  const auto same_optional = [](const std::optional<double>& x, const std::optional<double>& y) {
    if (x.has_value() != y.has_value()) return false;
    return !x || (std::isnan(*x) ? std::isnan(*y) : *x == *y);
  };
  EXPECT_TRUE(same_optional(a.eq_tilt_deg, b.eq_tilt_deg));
  EXPECT_TRUE(same_optional(a.eq_depth_error, b.eq_depth_error));
  EXPECT_TRUE(same_optional(a.eq_error_norm, b.eq_error_norm));
  EXPECT_TRUE(same_optional(a.stability_max_real, b.stability_max_real));
  EXPECT_TRUE(same_optional(a.lhat_l_min_real, b.lhat_l_min_real));
  EXPECT_EQ(a.simulation.reason, b.simulation.reason);
  EXPECT_EQ(a.simulation.detail, b.simulation.detail);
  EXPECT_EQ(a.simulation.converged, b.simulation.converged);
  EXPECT_EQ(a.simulation.t_final, b.simulation.t_final);
  EXPECT_EQ(a.simulation.final_tilt_deg, b.simulation.final_tilt_deg);
  EXPECT_EQ(a.simulation.final_depth, b.simulation.final_depth);
}

TEST(SweepRecord, CellsReadBackToTheSameRecordAndText) {
  for (const slvs::SweepRecord& r : sweep_records()) {
    const std::string cells = slvs::sweep_cells(r);
    const std::string row = std::to_string(r.index) + "," + cells;
    const slvs::SweepRecord back = slvs::sweep_record_from_row(row, r.values.size());
    expect_same(r, back);
    EXPECT_EQ(slvs::sweep_cells(back), cells);
  }
}

TEST(SweepRecord, RowsNotWrittenBySlvsAreRefusedNamingTheCell) {
  const slvs::SweepRecord r = sweep_records().front();
  const std::string row = "7," + slvs::sweep_cells(r);
  const auto refusal = [](const std::string& text, std::size_t parameters) {
    try {
      (void)slvs::sweep_record_from_row(text, parameters);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(refusal(row, 2), "accepted");
  // One parameter too many: the outcome cell (column 4) is then read as a number.
  EXPECT_NE(refusal(row, 3).find("cell 4: expected a number, got 'ok'"), std::string::npos)
      << refusal(row, 3);
  EXPECT_NE(refusal(row + ",1", 2).find("1 cells too many"), std::string::npos);
  EXPECT_NE(refusal(row.substr(0, row.rfind(',')), 2).find("missing"), std::string::npos);
  EXPECT_NE(refusal("x," + row.substr(2), 2).find("cell 1: expected an integer"),
            std::string::npos);
  std::string bad_number = row;
  bad_number.replace(bad_number.find(",0.30000000000000004,"), 21, ",0.3x,");
  EXPECT_NE(refusal(bad_number, 2).find("cell 2: expected a number, got '0.3x'"), std::string::npos)
      << refusal(bad_number, 2);
  std::string bad_name = row;
  bad_name.replace(bad_name.find(",stable,"), 8, ",steady,");
  EXPECT_NE(refusal(bad_name, 2).find("unknown value 'steady'"), std::string::npos);
}

TEST(SweepResult, TypedPointsGiveTheCsvAndItsTally) {
  const slvs::Scenario base = default_scenario();
  slvs::SweepOptions o;
  // Includes invalid points (a non-integer width) and ok ones.
  o.params = {{"controller.gain", 0.5, 1.5, 2}, {"camera.width", 600.5, 640, 2}};
  o.run.progress = false;
  o.run.threads = 1;
  const slvs::SweepResult result = slvs::run_sweep(base, o);
  ASSERT_EQ(result.points.size(), 4u);
  const std::string csv = slvs::sweep_csv(result);
  const std::vector<std::string> rows = data_rows(csv);
  ASSERT_EQ(rows.size(), 4u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    // The row of each point is what sweep_cells writes for the point computed alone.
    const slvs::SweepPoint direct = slvs::sweep_point(base, o, i);
    EXPECT_EQ(rows[i], std::to_string(i) + "," + slvs::sweep_cells(slvs::sweep_record(direct)));
  }
  EXPECT_EQ(result.points[0].outcome, slvs::SweepOutcome::kInvalid);
  EXPECT_EQ(result.points[1].outcome, slvs::SweepOutcome::kOk);
  // The counts from the typed records are the tally of the text, the old way.
  EXPECT_EQ(result.counts,
            tally_columns(rows, result.columns, {"outcome", "eq_kind", "stability", "sim_reason"}));
  EXPECT_EQ(result.counts.at("outcome").at("invalid"), 2u);
  EXPECT_EQ(result.counts.at("eq_kind").at(""), 2u);
}

TEST(BasinPoint, CellsReadBackToTheSameRecordAndText) {
  slvs::BasinPoint converged;
  converged.index = 3;
  converged.tilt_x_deg = -12.5;
  converged.tilt_y_deg = 1.0 / 7.0;
  converged.depth = 0.8;
  converged.values = {1.25};
  converged.cls = slvs::BasinClass::kConverged;
  converged.reason = slvs::StopReason::kConverged;
  converged.detail = "";
  converged.t_final = 3.75;
  converged.final_error_norm = 1e-7;
  converged.final_speed = kNaN;
  converged.final_tilt_deg = 0.01;
  converged.final_depth = 0.6;
  converged.steps = 1234;
  slvs::BasinPoint stalled = converged;
  stalled.cls = slvs::BasinClass::kStalled;
  stalled.reason = slvs::StopReason::kTimeLimit;
  stalled.detail = "slow, very \"slow\"";
  slvs::BasinPoint invalid;
  invalid.index = 0;
  invalid.values = {2.0};
  invalid.detail = "spot 2 outside_image";
  for (const slvs::BasinPoint& p : {converged, stalled, invalid}) {
    const std::string cells = slvs::basin_cells(p);
    const slvs::BasinPoint back =
        slvs::basin_point_from_row(std::to_string(p.index) + "," + cells, 1);
    EXPECT_EQ(slvs::basin_cells(back), cells);
    EXPECT_EQ(back.index, p.index);
    EXPECT_EQ(back.cls, p.cls);
    EXPECT_EQ(back.reason, p.reason);
    EXPECT_EQ(back.detail, p.detail);
    EXPECT_EQ(back.tilt_y_deg, p.tilt_y_deg);
    EXPECT_EQ(back.values, p.values);
    EXPECT_EQ(back.steps, p.steps);
    EXPECT_EQ(back.t_final, p.t_final);
  }
  EXPECT_THROW((void)slvs::basin_point_from_row("0," + slvs::basin_cells(converged), 0),
               std::invalid_argument);
}

TEST(BasinResult, TypedPointsGiveTheCsvAndItsTally) {
  const slvs::Scenario base = default_scenario();
  slvs::BasinOptions o;
  o.tilt_x = {"tilt_x", -70, 70, 3};
  o.tilt_y = {"tilt_y", 0, 0, 1};
  o.run.progress = false;
  o.run.threads = 1;
  const slvs::BasinResult result = slvs::run_basin(base, o);
  const std::vector<std::string> rows = data_rows(slvs::basin_csv(result));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(result.counts, tally_columns(rows, result.columns, {"class", "reason"}));
  const slvs::BasinSetup setup = slvs::prepare_basin(base, o);
  for (std::size_t i = 0; i < rows.size(); ++i)
    EXPECT_EQ(rows[i], std::to_string(i) + "," + slvs::basin_cells(slvs::basin_point(setup, o, i)));
}

}  // namespace
