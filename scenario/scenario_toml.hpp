// Scenario files: TOML <-> slvs::Scenario, validation, overrides and numeric key access.
//
// Every key is one entry of the schema (scenario_fields.hpp); docs/scenario.md documents them;
// scenarios/default.toml is the commented reference file (embedded in the library, see
// default_scenario_toml()).
//
// Keys are dotted paths from the file root, with [i] selecting an array element (0-based):
//   task.desired_depth              a scalar
//   errors.sensor_rotation_deg[1]   one element of a fixed-size array
//   surface.Q[0][2]                 one element of the 3x3 matrix
//   sensor.laser[2].origin          a key of one entry of an array of tables ([[sensor.laser]])
//
// Every error is reported as a ScenarioError whose message is one line starting with the full key
// path ("task.desired_depth: must be > 0, got -0.5"), except TOML syntax errors
// ("<source>:<line>:<column>: ..."), unreadable files ("scenario file '<path>': cannot open ...")
// and malformed overrides ("override '<text>': ...").
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <slvs/scenario/scenario.hpp>
#include <slvs/scenario/scenario_key.hpp>

namespace slvs::inline scenario {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses TOML text into a validated Scenario. Overrides are "key=value" strings where key is a
// dotted path (see above) and value is TOML syntax ("0.5", "[1,2,3]", "\"points\"",
// "{ origin = [0,0,0], direction = [0,0,1] }"). They are applied in order to the parsed table
// before validation; a later override of the same key wins. Indexing an array the text does not
// set (e.g. "errors.sensor_rotation_deg[1]=2" on a file without that key) starts from the default
// value of the array. source_name is used in TOML syntax error messages.
Scenario parse_scenario(std::string_view toml_text, const std::vector<std::string>& overrides = {},
                        std::string_view source_name = "scenario");

// Reads and parses a file (source name = the path).
Scenario load_scenario_file(const std::filesystem::path& path,
                            const std::vector<std::string>& overrides = {});

// Embedded copy of scenarios/default.toml.
std::string_view default_scenario_toml();

// Writes every key (optional keys only when set). For a validated scenario s,
// parse_scenario(scenario_to_toml(s)) equals s field by field (numbers are written in their
// shortest round-trip form).
std::string scenario_to_toml(const Scenario& s);

// Checks every range rule of the file format on an in-memory scenario and canonicalises it
// (direction vectors normalised, Q symmetrised, depth_value = 0 unless depth is kConstant).
// parse_scenario calls it; use it on scenarios built in code. Throws ScenarioError.
void validate_scenario(Scenario& s);

// Numeric value of a key (dotted path with array element syntax as above), e.g.
// "task.desired_depth", "errors.sensor_rotation_deg[1]", "surface.Q[0][1]",
// "sensor.laser[2].origin[0]", "task.point[3].position[2]", "camera.width",
// "simulation.max_steps", "task.depth" (only when depth is a number). Linked keys "K1+K2+..."
// name several keys that take one value (e.g. "errors.fx_scale+errors.fy_scale", a focal scale):
// their common value (an error when they differ). Throws ScenarioError for unknown, non-numeric
// or unset keys, and for indices out of range.
double scenario_number(const Scenario& s, std::string_view key);

// Copy of s with the key set to value, re-validated (so a direction element set here is followed
// by a normalisation of the whole vector; setting "task.depth" selects DepthChoice::kConstant;
// integer keys need an integral value; linked keys "K1+K2" are all set). Throws ScenarioError.
// Used by parameter sweeps.
Scenario with_scenario_number(const Scenario& s, std::string_view key, double value);

// The scenario enums' names (to_string, enum_from_string, enum_names) come from their tables in
// scenario.hpp (model/enum_names.hpp). DepthChoice::kConstant is "constant" (files write the
// number).

}  // namespace slvs::inline scenario
