// The scenario schema: one table of every key of a scenario file (name, type, rule, unit, doc
// line, and where it lives in slvs::Scenario), read by every part that handles keys: reading
// (scenario_read.cpp), validation (scenario_validate.cpp), writing (scenario_write.cpp), --set,
// key access (scenario_key.hpp) and the key tables of docs/scenario.md (scenario_docs.cpp).
// Adding a key to a scenario is one entry in scenario_fields.cpp (and its member in
// scenario.hpp): the defaults are the struct's.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <slvs/scenario/scenario.hpp>

namespace slvs::inline scenario {

// What a key holds, as written in files.
enum class FieldType {
  kString,          // "text"
  kEnum,            // one of the enum's names
  kInteger,         // int or long
  kBoolean,         // true or false
  kNumber,          // float (an integer literal is accepted)
  kVector,          // [a, b] or [a, b, c]
  kMatrix,          // [[a, b, c], [d, e, f], [g, h, i]]
  kOptionalVector,  // [a, b, c], or absent
  kDepth,           // task.depth: "true", "desired" or a number > 0
  kTables,          // [[section.name]]: an array of tables, each with its own fields
};

// The range rule of a key, checked by validate_scenario (with the message it gives).
enum class FieldRule {
  kNone,         // strings and enums: reading checks them
  kFinite,       // every element finite
  kPositive,     // finite, > 0 (each element)
  kNonNegative,  // finite, >= 0
  kOpenUnit,     // finite, in (0, 1)
  kDirection,    // finite, non-zero, normalised
  kAtLeastOne,   // integer >= 1
  kSymmetric,    // finite 3x3, symmetric within 1e-12, then symmetrised
};

// An enum field, by name.
struct EnumRef {
  void* value = nullptr;
  const char* (*name)(const void* value) = nullptr;              // its name
  bool (*assign)(void* value, std::string_view name) = nullptr;  // false for an unknown name
  std::string (*names)() = nullptr;                              // "a, b, c"
};

// task.depth: the choice, and the number when the choice is kConstant.
struct DepthRef {
  DepthChoice* choice = nullptr;
  double* value = nullptr;
};

// One field of one scenario (pointers into it).
using FieldRef =
    std::variant<std::string*, EnumRef, int*, long*, bool*, double*, Eigen::Vector2d*,
                 Eigen::Vector3d*, Eigen::Matrix3d*, std::optional<Eigen::Vector3d>*, DepthRef>;

struct TableSpec;

// The entries of an array of tables ([[sensor.laser]]): count, access, append.
struct TablesRef {
  std::size_t (*size)(void* owner) = nullptr;
  void* (*at)(void* owner, std::size_t i) = nullptr;
  void* (*append)(void* owner) = nullptr;
};

struct FieldSpec {
  std::string_view name;  // as in the file
  FieldType type = FieldType::kNumber;
  int length = 0;  // kVector, kOptionalVector: elements (2 or 3); kMatrix: rows = columns (3)
  FieldRule rule = FieldRule::kNone;
  std::string_view unit;     // docs: "m", "px", "deg", ... or ""
  std::string_view used_by;  // docs, [surface]: the surface types that read it ("" for all)
  std::string_view doc;      // docs: one line (Markdown)
  FieldRef (*ref)(void* owner) = nullptr;  // owner: the section (or entry) struct; not kTables
  // kTables only: the entries' fields, and access to them.
  const TableSpec* entry = nullptr;
  TablesRef tables;
  bool required = false;  // entry fields: must be given
};

// A table of the file: a section ([camera]), the top level, or an entry of an array of tables.
struct TableSpec {
  std::string_view path;     // "camera", "" (top level), "sensor.laser"
  std::string_view heading;  // docs: the section's title (entries: the line before their table)
  void* (*of)(Scenario& s) = nullptr;  // sections: the struct it fills; entries: unused
  std::vector<FieldSpec> fields;       // in file (and docs) order
  std::string_view intro = "";         // docs: a paragraph under the heading (Markdown)
};

// The top level (`name`) first, then the sections in file order: camera, sensor, surface, task,
// controller, errors, simulation.
const std::vector<TableSpec>& scenario_schema();

// The section named `name` ("camera"), or nullptr.
const TableSpec* find_section(std::string_view name);

// The field named `name` of `table`, or nullptr.
const FieldSpec* find_field(const TableSpec& table, std::string_view name);

// The key tables of docs/scenario.md (between its "keys:begin" and "keys:end" markers), made from
// the schema and the defaults of slvs::Scenario: `slvs keys --markdown` prints them, and a test
// checks that the docs hold exactly this text.
std::string scenario_keys_markdown();

}  // namespace slvs::inline scenario
