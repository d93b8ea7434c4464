// What slvs demo and slvs simulate share: one simulation of a scenario, written as an output
// directory (trajectory.csv, summary.json, scenario.toml and, when asked, plot.png), and the
// summary printed on stdout (docs/cli.md).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include <slvs/scenario/scenario.hpp>
#include <slvs/servo/simulate.hpp>

namespace slvs::cli {

// Simulates `scenario` with `plant` and writes every output into a staged directory `out`,
// committed at the very end (nothing is written when anything fails). `command` names the
// command in the directory's ownership marker. Returns the exit code (0).
int run_simulation_study(const Scenario& scenario, const std::string& out, PlantKind plant,
                         bool plot, const char* command);

// Title of plot.png, from summary.json's fields.
std::string plot_title(const nlohmann::ordered_json& summary);

}  // namespace slvs::cli
