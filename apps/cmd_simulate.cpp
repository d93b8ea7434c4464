// slvs simulate: a scenario file, simulated with the full-pose plant (or the reduced planar one,
// --planar); trajectory.csv, summary.json, scenario.toml (and plot.png with --plot) in --out
// (default results/<scenario name>).
#include <memory>

#include <slvs/scenario/scenario_toml.hpp>

#include "command_registry.hpp"
#include "commands.hpp"
#include "simulation_study.hpp"

namespace slvs::cli {
namespace {

struct SimulateCli {
  std::string scenario;
  std::vector<std::string> overrides;
  std::string out;
  bool planar = false;
  bool plot = false;
  CLI::Option* out_option = nullptr;
};

const CommandRegistration kSimulate("simulate", [](CLI::App& app) {
  auto cli = std::make_shared<SimulateCli>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "Simulate a scenario file and write trajectory.csv, summary.json, scenario.toml");
  sub->add_option("--scenario", cli->scenario, "Scenario file (TOML)")
      ->type_name("FILE")
      ->required();
  cli->out_option = sub->add_option("--out", cli->out, "Output directory (replaced on success)")
                        ->type_name("DIR")
                        ->default_str("results/<scenario name>");
  add_set_option(*sub, cli->overrides);
  sub->add_flag("--planar", cli->planar,
                "Use the reduced planar plant (true plane in the camera frame) instead of the "
                "full camera pose; laser features on a plane only");
  sub->add_flag("--plot", cli->plot, "Also write plot.png (needs Python 3 with matplotlib)");
  return RegisteredCommand{
      sub, [cli] {
        const Scenario scenario = load_scenario_file(cli->scenario, cli->overrides);
        const std::string out =
            cli->out_option->count() > 0 ? cli->out : "results/" + output_name(scenario.name);
        return run_simulation_study(scenario, out,
                                    cli->planar ? PlantKind::kPlanar : PlantKind::kFullPose,
                                    cli->plot, "simulate");
      }};
});

}  // namespace
}  // namespace slvs::cli
