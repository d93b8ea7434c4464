// slvs features: the features, error, interaction matrices and spots at the scenario's initial
// pose, as JSON on stdout (docs/cli.md).
#include <iostream>
#include <memory>

#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/servo/servo_system.hpp>

#include "command_options.hpp"
#include "command_registry.hpp"
#include "json_output.hpp"

namespace slvs::cli {
namespace {

int run(const ScenarioInput& input) {
  const Scenario scenario = input.load();
  const ServoSystem sys = build_servo_system(scenario);
  const Pose<double> start = pose_from_position_rotation_deg<double>(
      scenario.task.initial_position, scenario.task.initial_rotation_deg);
  const Evaluation ev = evaluate_pose(sys, start);
  std::cout << features_json(sys, start, ev).dump(2) << std::endl;
  return 0;
}

const Command<ScenarioInput> kFeatures(
    "features",
    "Print the features, error, interaction matrices and spots at the scenario's initial pose "
    "as JSON",
    [](CLI::App* sub, ScenarioInput* cli) { add_scenario_input(*sub, *cli); },
    [](ScenarioInput* cli) { return run(*cli); });

}  // namespace
}  // namespace slvs::cli
