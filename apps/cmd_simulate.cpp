// slvs simulate: a scenario file, simulated with the full-pose plant (or the reduced planar one,
// --planar); trajectory.csv, summary.json, scenario.toml (and plot.png with --plot) in --out
// (default results/<scenario name>).
#include <memory>

#include <slvs/scenario/scenario_toml.hpp>

#include "command_options.hpp"
#include "command_registry.hpp"
#include "commands.hpp"
#include "simulation_study.hpp"

namespace slvs::cli {
namespace {

struct SimulateCli {
  ScenarioInput input;
  OutputOption out;
  bool planar = false;
  bool plot = false;
};

const Command<SimulateCli> kSimulate(
    "simulate", "Simulate a scenario file and write trajectory.csv, summary.json, scenario.toml",
    [](CLI::App* sub, SimulateCli* cli) {
      add_scenario_input(*sub, cli->input);
      add_out_option(*sub, cli->out, "results/<scenario name>");
      sub->add_flag("--planar", cli->planar,
                    "Use the reduced planar plant (true plane in the camera frame) instead of the "
                    "full camera pose; laser features on a plane only");
      sub->add_flag("--plot", cli->plot, "Also write plot.png (needs Python 3 with matplotlib)");
    },
    [](SimulateCli* cli) {
      const Scenario scenario = cli->input.load();
      const std::string out = cli->out.or_default("results/" + output_name(scenario.name));
      return run_simulation_study(scenario, out,
                                  cli->planar ? PlantKind::kPlanar : PlantKind::kFullPose,
                                  cli->plot, "simulate");
    });

}  // namespace
}  // namespace slvs::cli
