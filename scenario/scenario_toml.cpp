// Scenario files: parsing TOML text and files, with --set overrides applied to the parsed table
// (scenario_toml.hpp). The keys themselves are the schema's (scenario_fields.hpp): reading
// scenario_read.cpp, validation scenario_validate.cpp, writing scenario_write.cpp, key access
// scenario_key.cpp.
#include <slvs/scenario/scenario_toml.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <slvs/scenario/scenario_io.hpp>
#include <slvs/scenario/scenario_path.hpp>
#include <slvs/scenario/scenario_text.hpp>

namespace slvs::inline scenario {
namespace {

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r\n");
  return text.substr(first, last - first + 1);
}

std::string parse_error_message(const toml::parse_error& e, std::string_view source_name) {
  return std::string(source_name) + ":" + std::to_string(e.source().begin.line) + ":" +
         std::to_string(e.source().begin.column) + ": invalid TOML: " + one_line(e.description());
}

// The struct defaults as a table: arrays an override indexes but the text does not set start
// from here.
const toml::table& default_table() {
  static const toml::table table =
      toml::parse(std::string_view(scenario_to_toml(Scenario{})), std::string_view("defaults"));
  return table;
}

void apply_override(toml::table& root, const std::string& text) {
  const std::string context = "override " + quote(text);
  const auto equals = text.find('=');
  if (equals == std::string::npos) fail(context, "expected key=value");
  const std::string_view key = trim(std::string_view(text).substr(0, equals));
  const std::string_view value = trim(std::string_view(text).substr(equals + 1));
  if (key.empty()) fail(context, "empty key");
  if (value.empty()) fail(context, "empty value");
  const auto path = parse_key_path(key, context);

  const std::string source = "v = " + std::string(value);
  toml::table parsed;
  try {
    parsed = toml::parse(std::string_view(source), std::string_view("override"));
  } catch (const toml::parse_error& e) {
    const bool bare_word = std::all_of(value.begin(), value.end(), [](char c) {
      return std::isalpha(static_cast<unsigned char>(c)) || c == '_';
    });
    fail(context, "invalid TOML value: " + one_line(e.description()) +
                      (bare_word ? " (strings must be quoted, e.g. " + std::string(key) + "=\"" +
                                       std::string(value) + "\")"
                                 : std::string()));
  }
  if (parsed.size() != 1 || parsed.get("v") == nullptr) {
    fail(context, "invalid TOML value: expected a single value");
  }
  const toml::node& new_value = *parsed.get("v");

  toml::node* current = &root;
  const toml::node* fallback = &default_table();
  std::string walked;
  for (std::size_t s = 0; s < path.size(); ++s) {
    const PathSegment& segment = path[s];
    const bool last_segment = s + 1 == path.size();
    toml::table* table = current->as_table();
    if (table == nullptr) fail(context, quote(walked) + " is not a table");
    const toml::node* fallback_child = fallback != nullptr && fallback->is_table()
                                           ? fallback->as_table()->get(segment.name)
                                           : nullptr;
    walked = join(walked, segment.name);
    if (last_segment && segment.indices.empty()) {
      table->insert_or_assign(segment.name, new_value);
      return;
    }
    toml::node* child = table->get(segment.name);
    if (child == nullptr) {
      if (!segment.indices.empty()) {
        if (fallback_child == nullptr)
          fail(context, quote(walked) + " is not set, cannot index it");
        table->insert_or_assign(segment.name, *fallback_child);
      } else {
        table->insert_or_assign(segment.name, toml::table{});
      }
      child = table->get(segment.name);
    }
    fallback = fallback_child;
    for (std::size_t k = 0; k < segment.indices.size(); ++k) {
      toml::array* array = child->as_array();
      if (array == nullptr) fail(context, quote(walked) + " is not an array");
      const std::size_t index = segment.indices[k];
      if (index >= array->size()) {
        fail(context, "index " + std::to_string(index) + " out of range for " + quote(walked) +
                          " (" + std::to_string(array->size()) + " elements)");
      }
      walked = indexed(walked, index);
      fallback =
          fallback != nullptr && fallback->is_array() ? fallback->as_array()->get(index) : nullptr;
      if (last_segment && k + 1 == segment.indices.size()) {
        array->replace(array->cbegin() + static_cast<std::ptrdiff_t>(index), new_value);
        return;
      }
      child = array->get(index);
    }
    current = child;
  }
}

}  // namespace

Scenario parse_scenario(std::string_view toml_text, const std::vector<std::string>& overrides,
                        std::string_view source_name) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& e) {
    throw ScenarioError(parse_error_message(e, source_name));
  }
  for (const auto& text : overrides) apply_override(root, text);
  Scenario s = read_scenario(root);
  validate_scenario(s);
  return s;
}

Scenario load_scenario_file(const std::filesystem::path& path,
                            const std::vector<std::string>& overrides) {
  const std::string context = "scenario file '" + path.string() + "'";
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(context, "cannot open (is a directory)");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(context, std::string("cannot open (") + std::strerror(errno) + ")");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(context, std::string("cannot read (") + std::strerror(errno) + ")");
  return parse_scenario(text.str(), overrides, path.string());
}

}  // namespace slvs::inline scenario
