// The scenario schema (scenario/scenario_fields.hpp) as one property suite over every key: each
// numeric key is read, set, validated by its rule, written and read back through the same table
// that reading, validation, writing, --set and key access use; the docs' key tables are the
// generated ones. A key added to the schema is covered by every test here without a new line.
#include <slvs/scenario/scenario_fields.hpp>
#include <slvs/scenario/scenario_key.hpp>
#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/servo/simulate.hpp>

#include "scenario_builders.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace slvs {
namespace {

struct NumericKey {
  std::string key;
  const FieldSpec* field;
};

// Every numeric key of the schema, element by element ("surface.Q[1][1]",
// "sensor.laser[2].direction[0]"), for the entries `owner` (the struct `table` describes) has.
void collect(const std::string& path, const TableSpec& table, void* owner,
             std::vector<NumericKey>& out) {
  for (const FieldSpec& f : table.fields) {
    const std::string key = path.empty() ? std::string(f.name) : path + "." + std::string(f.name);
    switch (f.type) {
      case FieldType::kString:
      case FieldType::kEnum:
      case FieldType::kBoolean:
        break;
      case FieldType::kTables:
        for (std::size_t i = 0; i < f.tables.size(owner); ++i)
          collect(key + "[" + std::to_string(i) + "]", *f.entry, f.tables.at(owner, i), out);
        break;
      case FieldType::kInteger:
      case FieldType::kNumber:
      case FieldType::kDepth:
        out.push_back({key, &f});
        break;
      case FieldType::kVector:
      case FieldType::kOptionalVector:
        for (int i = 0; i < f.length; ++i) out.push_back({key + "[" + std::to_string(i) + "]", &f});
        break;
      case FieldType::kMatrix:
        // The diagonal: an off-diagonal element set alone would make Q asymmetric.
        for (int i = 0; i < 3; ++i)
          out.push_back({key + "[" + std::to_string(i) + "][" + std::to_string(i) + "]", &f});
        break;
    }
  }
}

// Every numeric key of `s` (rich_scenario: every array of tables has entries and every optional
// key is set, so that every key of the schema names numbers).
std::vector<NumericKey> numeric_keys(Scenario s) {
  std::vector<NumericKey> keys;
  for (const TableSpec& section : scenario_schema())
    collect(std::string(section.path), section, section.of(s), keys);
  return keys;
}

// A value the key's rule accepts, different from `old` (for a direction element: one that changes
// the normalised vector).
double valid_value(const FieldSpec& f, double old) {
  if (f.type == FieldType::kInteger) return old + 7.0;  // any integer rule (kAtLeastOne, kNone)
  switch (f.rule) {
    case FieldRule::kDirection:
      return old != 0.0 ? -old : 0.5;
    case FieldRule::kOpenUnit:
      return old == 0.25 ? 0.5 : 0.25;
    default:
      return std::abs(old) + 0.375;
  }
}

std::string text_of(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

bool throws_negative_max_step() {
  try {
    (void)parse_scenario(default_scenario_toml(), {"simulation.max_step=-0.1"});
  } catch (const ScenarioError& e) {
    return std::string(e.what()) == "simulation.max_step: must be >= 0, got -0.1";
  }
  return false;
}

TEST(ScenarioSchema, EveryKeyIsUniqueAndDocumented) {
  for (const TableSpec& section : scenario_schema()) {
    std::vector<std::string_view> names;
    for (const FieldSpec& f : section.fields) {
      EXPECT_FALSE(f.doc.empty()) << section.path << "." << f.name << " has no doc line";
      EXPECT_EQ(std::count(names.begin(), names.end(), f.name), 0)
          << section.path << "." << f.name << " is listed twice";
      names.push_back(f.name);
    }
  }
  // More than the seven sections' worth of keys, and none lost on the way.
  EXPECT_GE(numeric_keys(testing::rich_scenario()).size(), 80u);
}

TEST(ScenarioSchema, EveryNumericKeyReadsTheStructAndSetsIt) {
  const Scenario base = testing::rich_scenario();
  for (const NumericKey& k : numeric_keys(base)) {
    SCOPED_TRACE(k.key);
    const ScenarioKey key(k.key);
    const double old = key.get(base);
    EXPECT_TRUE(std::isfinite(old));
    const double value = valid_value(*k.field, old);
    const Scenario changed = key.with(base, value);
    if (k.field->rule == FieldRule::kDirection) {
      // A direction is normalised: the element moves, the vector keeps norm 1.
      EXPECT_NE(key.get(changed), old);
    } else {
      EXPECT_EQ(key.get(changed), value);
    }
    // Written and read back: the same number, bit for bit.
    const Scenario back = parse_scenario(scenario_to_toml(changed));
    EXPECT_EQ(key.get(back), key.get(changed));
    // --set with the same key gives the same scenario.
    const Scenario by_set = parse_scenario(scenario_to_toml(base), {k.key + "=" + text_of(value)});
    EXPECT_EQ(key.get(by_set), key.get(changed));
  }
}

TEST(ScenarioSchema, EveryRuleRejectsWhatItForbidsNamingTheKey) {
  const Scenario base = testing::rich_scenario();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int checked = 0;
  for (const NumericKey& k : numeric_keys(base)) {
    SCOPED_TRACE(k.key);
    const ScenarioKey key(k.key);
    std::string message;
    const auto rejects = [&](double value, const std::string& expected) {
      try {
        (void)key.with(base, value);
      } catch (const ScenarioError& e) {
        message = e.what();
        return message.find(expected) != std::string::npos;
      }
      return false;
    };
    if (k.field->type != FieldType::kInteger) {
      EXPECT_TRUE(rejects(nan, "must be a finite number")) << message;
    }
    switch (k.field->rule) {
      case FieldRule::kPositive:
        EXPECT_TRUE(rejects(-1.0, "must be > 0")) << message;
        ++checked;
        break;
      case FieldRule::kNonNegative:
        EXPECT_TRUE(rejects(-1.0, "must be >= 0")) << message;
        ++checked;
        break;
      case FieldRule::kOpenUnit:
        EXPECT_TRUE(rejects(1.5, "must be in (0, 1)")) << message;
        ++checked;
        break;
      case FieldRule::kAtLeastOne:
        EXPECT_TRUE(rejects(0.0, "must be >= 1")) << message;
        EXPECT_TRUE(rejects(2.5, "must be an integer")) << message;
        ++checked;
        break;
      default:
        break;
    }
    // The message starts with the key (or, for a direction, the vector it is part of).
    if (!message.empty()) {
      const std::string vector = k.key.substr(0, k.key.rfind('['));
      EXPECT_EQ(message.rfind(k.field->rule == FieldRule::kDirection ? vector : k.key, 0), 0u)
          << message;
    }
  }
  EXPECT_GE(checked, 20);
}

TEST(ScenarioSchema, UnknownKeysListTheSchemasNames) {
  for (const TableSpec& section : scenario_schema()) {
    if (section.path.empty()) continue;
    SCOPED_TRACE(std::string(section.path));
    try {
      (void)parse_scenario("[" + std::string(section.path) + "]\nnot_a_key = 1\n");
      ADD_FAILURE() << "accepted an unknown key";
    } catch (const ScenarioError& e) {
      const std::string m = e.what();
      EXPECT_EQ(
          m.rfind(std::string(section.path) + ".not_a_key: unknown key (expected one of: ", 0), 0u)
          << m;
      for (const FieldSpec& f : section.fields)
        EXPECT_NE(m.find(std::string(f.name)), std::string::npos) << f.name << " not listed: " << m;
    }
  }
}

TEST(ScenarioSchema, DocsHoldTheGeneratedKeyTables) {
  const std::filesystem::path docs =
      std::filesystem::path(SLVS_SOURCE_DIR) / "docs" / "scenario.md";
  std::ifstream in(docs);
  ASSERT_TRUE(in) << docs;
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const std::string begin =
      "<!-- keys:begin (generated by `slvs keys --markdown`; do not edit) -->\n";
  const std::string end = "<!-- keys:end -->";
  const auto b = s.find(begin);
  const auto e = s.find(end);
  ASSERT_NE(b, std::string::npos) << "no keys:begin marker in " << docs;
  ASSERT_NE(e, std::string::npos) << "no keys:end marker in " << docs;
  EXPECT_EQ(s.substr(b + begin.size(), e - b - begin.size()), scenario_keys_markdown() + "\n")
      << "docs/scenario.md is stale: regenerate its key tables with `slvs keys --markdown`";
}

// simulation.max_step, the key added with the schema (one entry in scenario_fields.cpp, one line
// in simulate.cpp): CVODE's step never exceeds it, so the run takes at least t / max_step steps,
// and the result agrees with the unbounded run to the integration tolerance.
TEST(ScenarioSchema, SimulationMaxStepBoundsTheIntegratorsStep) {
  const Scenario base = parse_scenario(default_scenario_toml());
  EXPECT_EQ(base.simulation.max_step, 0.0);
  const SimulationResult free_run = simulate(build_servo_system(base));
  const Scenario bounded = ScenarioKey("simulation.max_step").with(base, 0.005);
  const SimulationResult capped = simulate(build_servo_system(bounded));
  ASSERT_TRUE(free_run.summary.converged);
  ASSERT_TRUE(capped.summary.converged);
  EXPECT_GE(double(capped.summary.steps), capped.summary.t_final / 0.005);
  EXPECT_LT(free_run.summary.steps, capped.summary.steps / 2);
  EXPECT_NEAR(capped.summary.t_final, free_run.summary.t_final, 1e-3);
  EXPECT_NEAR(capped.summary.final_tilt_deg, free_run.summary.final_tilt_deg, 1e-4);
  EXPECT_TRUE(throws_negative_max_step());
}

}  // namespace
}  // namespace slvs
