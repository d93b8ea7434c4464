// Reading a scenario from parsed TOML (internal to scenario/: parse_scenario and --set use it).
#pragma once

#include <toml++/toml.h>

#include <slvs/scenario/scenario.hpp>

namespace slvs::inline scenario {

// Every key of `root` into a Scenario (defaults for the keys it does not set), by the schema
// (scenario_fields.hpp). Throws ScenarioError for unknown keys or tables, wrong types, unknown
// enum names and missing required keys; ranges are validate_scenario's.
Scenario read_scenario(const toml::table& root);

}  // namespace slvs::inline scenario
