// slvs demo: the embedded default scenario (scenarios/default.toml), simulated with the full-pose
// plant; trajectory.csv, summary.json, scenario.toml and plot.png in --out (default results/demo).
#include <memory>

#include <slvs/scenario/scenario_toml.hpp>

#include "command_options.hpp"
#include "command_registry.hpp"
#include "simulation_study.hpp"

namespace slvs::cli {
namespace {

struct DemoCli {
  std::vector<std::string> overrides;
  OutputOption out;
};

const Command<DemoCli> kDemo(
    "demo",
    "Simulate the embedded default scenario (scenarios/default.toml) and write trajectory.csv, "
    "summary.json, scenario.toml and plot.png",
    [](CLI::App* sub, DemoCli* cli) {
      add_out_option(*sub, cli->out, "results/demo");
      add_set_option(*sub, cli->overrides);
    },
    [](DemoCli* cli) {
      const Scenario scenario =
          parse_scenario(default_scenario_toml(), cli->overrides, "default scenario");
      return run_simulation_study(scenario, cli->out.or_default("results/demo"),
                                  PlantKind::kFullPose, true, "demo");
    });

}  // namespace
}  // namespace slvs::cli
