// What the point-analysis commands (slvs sweep, slvs basin) share on the command line: the run
// options of parallel/point_runner.hpp and the MPI error rule.
#pragma once

#include <CLI/CLI.hpp>

#include <slvs/parallel/point_runner.hpp>

namespace slvs::cli {

// --threads T (OpenMP threads per process), --resume (replay DIR.partial/), --quiet (no
// progress on stderr).
inline void add_point_run_options(CLI::App& command, int& threads, bool& resume, bool& quiet) {
  command
      .add_option("--threads", threads,
                  "OpenMP threads per process (default: OMP_NUM_THREADS or all cores)")
      ->type_name("T")
      ->check(CLI::Range(1, 4096));
  command.add_flag("--resume", resume,
                   "Continue an interrupted run from its journal DIR.partial/ (same arguments)");
  command.add_flag("--quiet", quiet, "No progress lines on stderr");
}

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

}  // namespace slvs::cli
