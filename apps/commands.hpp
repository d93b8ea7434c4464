// The slvs subcommands (docs/cli.md). Each returns the process exit code and throws on errors
// (ScenarioError, ServoError, OutputError, CliError...), which main() reports.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace slvs::cli {

struct RunOptions {
  std::vector<std::string> overrides;  // --set key=value, in order
  std::optional<std::string> out;      // --out DIR
  bool planar = false;                 // --planar
  bool plot = false;                   // --plot (always on for demo)
};

// demo: the embedded default scenario, outputs in --out (default results/demo) with plot.png.
int run_demo(const RunOptions& options);

// simulate: a scenario file, outputs in --out (default results/<scenario name>).
int run_simulate(const std::string& scenario_file, const RunOptions& options);

// features: JSON report at the scenario's initial pose on stdout.
int run_features(const std::string& scenario_file, const std::vector<std::string>& overrides);

// plot: (re)writes DIR/plot.png from DIR/trajectory.csv; print_script: the embedded script on
// stdout instead.
int run_plot(const std::string& directory, bool print_script);

// The default output directory name for a scenario name: characters other than letters, digits,
// '.', '_' and '-' become '_'; "" / "." / ".." become "scenario".
std::string output_name(const std::string& scenario_name);

}  // namespace slvs::cli
