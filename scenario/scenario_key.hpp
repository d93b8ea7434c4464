// A numeric scenario key, resolved once against the schema (scenario_fields.hpp) and then read
// or set in any scenario without parsing its text again: what sweep, basin, certify and optimise
// use for their --param keys.
//
// Keys are dotted paths with [i] selecting an array element (scenario_toml.hpp):
// "task.desired_depth", "errors.sensor_rotation_deg[1]", "surface.Q[0][1]",
// "sensor.laser[2].origin[0]", "task.point[3].position[2]", "camera.width",
// "simulation.max_steps", "task.depth" (only when depth is a number). Linked keys "K1+K2+..."
// name several keys that take one value (e.g. "errors.fx_scale+errors.fy_scale").
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <slvs/scenario/scenario.hpp>

namespace slvs::inline scenario {

struct TableSpec;
struct FieldSpec;

class ScenarioKey {
 public:
  // Parses and resolves the key. Throws ScenarioError, the message starting with the key, for a
  // malformed path, an unknown or non-numeric key, a table, a missing or extra element index, or
  // an element index beyond a fixed-size array. (Entry indices of arrays of tables, and whether
  // an optional key is set, depend on the scenario: get and set check them.)
  explicit ScenarioKey(std::string_view text);

  const std::string& text() const { return text_; }

  // The value in s: linked keys' common value (an error when they differ). Throws ScenarioError
  // for an entry index out of range in s, an unset optional key, or a task.depth that is not a
  // number.
  double get(const Scenario& s) const;

  // Sets the value in s (every linked key), without validating s (validate_scenario does):
  // integer keys need an integral value in range; setting task.depth selects
  // DepthChoice::kConstant. Throws ScenarioError.
  void set(Scenario& s, double value) const;

  // A copy of s with the value set and validated (validate_scenario), key by key for linked keys
  // (so a direction element set here is followed by a normalisation of the whole vector).
  // Throws ScenarioError. What with_scenario_number does.
  Scenario with(const Scenario& s, double value) const;

 private:
  // One key of a link, resolved.
  struct Part {
    std::string text;
    const TableSpec* section = nullptr;
    const FieldSpec* field = nullptr;  // of the section, or the array of tables
    std::optional<std::size_t> entry;  // arrays of tables: the entry
    const FieldSpec* entry_field = nullptr;
    std::vector<std::size_t> element;  // indices into a vector or matrix
  };
  struct Slot;  // the number a part names in one scenario
  static Part resolve(std::string_view text);
  static Slot slot(const Part& p, Scenario& s);
  static void set_part(const Part& p, Scenario& s, double value);

  std::string text_;
  std::vector<Part> parts_;
};

}  // namespace slvs::inline scenario
