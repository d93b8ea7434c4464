// What the point-analysis commands (slvs sweep, slvs basin) share on the command line: the run
// options of parallel/point_runner.hpp, the MPI error rule, and the summaries of their counts and
// timing.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <slvs/analysis/point_analysis.hpp>
#include <slvs/parallel/point_runner.hpp>
#include <slvs/scenario/scenario.hpp>

#include "command_options.hpp"

namespace slvs::cli {

// --threads T (OpenMP threads per process), --resume (replay DIR.partial/), --quiet (no
// progress on stderr), bound into `run`.
void add_point_run_options(CLI::App& command, PointRunOptions& run);

// What the command lines of sweep and basin share.
struct PointStudyCli {
  ScenarioInput input;
  std::vector<std::string> params;  // --param KEY=LO:HI:N ...
  OutputOption out;
  bool no_plot = false;
};
// --scenario, --set, --param (with `param_help`), --out (default results/<scenario
// name>-<command>), the run options into `run`, --no-plot (<command>.png).
void add_point_study_options(CLI::App& command, PointStudyCli& cli, PointRunOptions& run,
                             const std::string& command_name, const std::string& param_help);

// Runs `command`; under MPI, an error on a rank other than 0 is left to rank 0 to report (every
// rank sees the same input errors; errors while computing are shared between the ranks): that
// rank exits 2 silently.
template <class Command>
int run_reporting_on_root(Command&& command) {
  try {
    return command();
  } catch (...) {
    if (process_group().root()) throw;
    return 2;
  }
}

// counts[column][value] as summary.json holds it ({"column": {"value": n}}; "" is "none").
nlohmann::ordered_json counts_json(
    const std::map<std::string, std::map<std::string, std::size_t>>& counts);
// "value n, value n, ..." of one column ("" is "none"); "" when the column has no counts.
std::string counts_line(const std::map<std::string, std::map<std::string, std::size_t>>& counts,
                        const std::string& column);
// summary.json's "timing": seconds, points per second, computed and resumed points, threads,
// processes.
nlohmann::ordered_json timing_json(const PointRunResult& run);

using Counts = std::map<std::string, std::map<std::string, std::size_t>>;

// What a point analysis writes (the result's table and the command's own summary keys).
struct PointStudyTable {
  std::string csv;  // <command>.csv
  std::size_t points = 0;
  std::vector<std::string> columns;
  Counts counts;
  PointRunResult run;
};

template <class Point>
PointStudyTable study_table(const PointResults<Point>& result, std::string csv) {
  return {std::move(csv), result.points.size(), result.columns, result.counts, result.run};
}

// Writes DIR/<command>.csv, summary.json, scenario.toml and, with a plot script,
// <command>.png (the script run on the CSV and summary.json), all at once; then removes the
// journal. summary.json holds command, scenario, scenario_file, overrides, the keys of
// `specific` in order, points, columns, counts, timing and files. Returns the outputs listing.
std::string write_point_study(const std::string& command, const std::string& dir,
                              const ScenarioInput& input, const Scenario& base,
                              const PointStudyTable& table, const nlohmann::ordered_json& specific,
                              std::string_view plot_script, const PointRunOptions& run);

}  // namespace slvs::cli
