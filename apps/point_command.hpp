// What the point-analysis commands (slvs sweep, slvs basin) share on the command line: the run
// options of parallel/point_runner.hpp, the MPI error rule, and the summaries of their counts and
// timing.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <map>
#include <string>

#include <slvs/parallel/point_runner.hpp>

namespace slvs::cli {

// --threads T (OpenMP threads per process), --resume (replay DIR.partial/), --quiet (no
// progress on stderr), bound into `run`.
void add_point_run_options(CLI::App& command, PointRunOptions& run);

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

}  // namespace slvs::cli
