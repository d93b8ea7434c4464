// slvs basin: the closed loop from a grid of initial tilts (and depths, and other numeric keys),
// each start classified (analysis/basin.hpp; docs/analysis.md).
//
//   slvs basin --scenario FILE [--grid tilt_x=LO:HI:N] [--grid tilt_y=LO:HI:N]
//              [--grid depth=LO:HI:N] [--param KEY=LO:HI:N ...] [--out DIR] [--set ...]
//              [--threads T] [--resume] [--full-pose] [--no-plot] [--quiet]
//
// Writes DIR/basin.csv, summary.json, scenario.toml and basin.png (default DIR:
// results/<scenario name>-basin) at the end; journal and MPI as for slvs sweep.
#include <iostream>
#include <memory>

#include <slvs/analysis/basin.hpp>
#include <slvs/io/output_files.hpp>
#include <slvs/io/plot_script.hpp>
#include <slvs/scenario/scenario_toml.hpp>

#include "command_options.hpp"
#include "command_registry.hpp"
#include "commands.hpp"
#include "json_output.hpp"
#include "plot.hpp"
#include "point_command.hpp"

namespace slvs::cli {

std::string_view basin_plot_script();  // apps/basin_plot.py, embedded at build time

namespace {

using json = nlohmann::ordered_json;

struct BasinCli : PointStudyCli {
  std::vector<std::string> grids;
  BasinOptions options;  // --full-pose, --threads, --resume, --quiet bound here
};

json range_json(const ParamRange& r) {
  return {{"key", r.key}, {"lo", json_number(r.lo)}, {"hi", json_number(r.hi)}, {"count", r.count}};
}

int run(BasinCli& cli) {
  const Scenario base = cli.input.load();
  BasinOptions& options = cli.options;
  set_basin_grid(options, cli.grids);
  for (const std::string& text : cli.params)
    options.params.push_back(parse_param_range(text, "--param", true));
  (void)prepare_basin(base, options);  // every input error before any output

  const std::string out = cli.out.or_default("results/" + output_name(base.name) + "-basin");
  CommandOutputs::probe(out, "basin");
  options.run.journal_dir = journal_directory_for(out);

  const BasinResult result = run_basin(base, options);
  if (!result.run.root) return 0;

  json axes = json::array();
  for (const ParamRange& r : result.axes) axes.push_back(range_json(r));
  json params = json::array();
  for (const ParamRange& r : options.params) params.push_back(r.key);
  const json specific = {{"plant", to_string(result.plant)},
                         {"feature_set", slvs::to_string(base.task.features)},
                         {"initial_depth", json_number(result.initial_depth)},
                         {"axes", axes},
                         {"params", params},
                         {"stall_ratio", json_number(options.stall_ratio)},
                         {"boundary_margin", json_number(options.boundary_margin)},
                         {"tolerance", json_number(base.simulation.tolerance)}};
  const std::string listing = write_point_study(
      "basin", out, cli.input, base, study_table(result, basin_csv(result)), specific,
      cli.no_plot ? std::string_view() : basin_plot_script(), options.run);

  std::string shape;
  for (const ParamRange& r : result.axes)
    shape += (shape.empty() ? "" : " x ") + std::to_string(r.count) + " " + r.key;
  std::cout << "basin '" << base.name << "': " << result.points.size() << " starts (" << shape
            << "), " << to_string(result.plant) << " plant\n"
            << "  classes:     " << counts_line(result.counts, "class") << "\n"
            << "  outputs:     " << listing << std::endl;
  return 0;
}

const Command<BasinCli> kBasin(
    "basin",
    "Simulate from a grid of initial tilts about the camera x and y axes (and depths) and "
    "classify each start (converged, stalled, spot_lost, diverged, time_limit); writes "
    "basin.csv, summary.json, scenario.toml, basin.png",
    [](CLI::App* sub, BasinCli* cli) {
      add_point_study_options(*sub, *cli, cli->options.run, "basin",
                              "Also vary a numeric scenario key (grid)");
      add_repeated_option(
          *sub, "--grid", cli->grids,
          "Start grid axis: tilt_x, tilt_y (deg, default -80:80:33 each) or depth (m, "
          "default: the scenario's initial depth)",
          "AXIS=LO:HI:N");
      sub->add_flag("--full-pose", cli->options.full_pose,
                    "Simulate the full camera pose even where the reduced planar model applies");
    },
    [](BasinCli* cli) { return run_reporting_on_root([&] { return run(*cli); }); });

}  // namespace
}  // namespace slvs::cli
