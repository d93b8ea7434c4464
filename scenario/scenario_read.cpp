// Reading a scenario from a parsed TOML table (scenario_io.hpp), key by key from the schema
// (scenario_fields.hpp): types, unknown keys and tables, enum names, required keys. Ranges are
// checked afterwards on the struct (validate_scenario).
#include <slvs/scenario/scenario_io.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>

#include <slvs/scenario/scenario_fields.hpp>
#include <slvs/scenario/scenario_text.hpp>

namespace slvs::inline scenario {
namespace {

// "got ..." part of a type error.
std::string describe(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "string " + quote(n.as_string()->get());
    case toml::node_type::integer:
      return "integer " + std::to_string(n.as_integer()->get());
    case toml::node_type::floating_point:
      return "float " + shortest_number(n.as_floating_point()->get());
    case toml::node_type::boolean:
      return std::string("boolean ") + (n.as_boolean()->get() ? "true" : "false");
    case toml::node_type::array:
      return "an array of " + std::to_string(n.as_array()->size()) + " element" +
             (n.as_array()->size() == 1 ? "" : "s");
    case toml::node_type::table:
      return "a table";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    default:
      return "nothing";
  }
}

bool boolean_from(const toml::node& n, const std::string& key) {
  if (const auto* b = n.as_boolean()) return b->get();
  fail(key, "must be true or false, got " + describe(n));
}

double number_from(const toml::node& n, const std::string& key) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  if (const auto* f = n.as_floating_point()) return f->get();
  fail(key, "must be a number, got " + describe(n));
}

template <int N>
Eigen::Matrix<double, N, 1> vector_from(const toml::node& n, const std::string& key) {
  const auto* array = n.as_array();
  if (array == nullptr || array->size() != static_cast<std::size_t>(N)) {
    fail(key, "must be an array of " + std::to_string(N) + " numbers, got " + describe(n));
  }
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = number_from(*array->get(i), indexed(key, i));
  return v;
}

Eigen::Matrix3d matrix_from(const toml::node& n, const std::string& key) {
  const auto* array = n.as_array();
  if (array == nullptr || array->size() != 3) {
    fail(key,
         "must be a 3x3 array of numbers ([[a, b, c], [d, e, f], [g, h, i]]), got " + describe(n));
  }
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i) m.row(i) = vector_from<3>(*array->get(i), indexed(key, i));
  return m;
}

template <class Int>
Int integer_from(const toml::node& n, const std::string& key) {
  const auto* i = n.as_integer();
  if (i == nullptr) fail(key, "must be an integer, got " + describe(n));
  const std::int64_t v = i->get();
  if (v < static_cast<std::int64_t>(std::numeric_limits<Int>::min()) ||
      v > static_cast<std::int64_t>(std::numeric_limits<Int>::max())) {
    fail(key, "out of range, got " + std::to_string(v));
  }
  return static_cast<Int>(v);
}

std::string string_from(const toml::node& n, const std::string& key) {
  const auto* s = n.as_string();
  if (s == nullptr) fail(key, "must be a string, got " + describe(n));
  return s->get();
}

void enum_from(const toml::node& n, const std::string& key, const EnumRef& e) {
  const auto* s = n.as_string();
  if (s == nullptr) fail(key, "must be a string (one of: " + e.names() + "), got " + describe(n));
  if (!e.assign(e.value, s->get()))
    fail(key, "unknown value " + quote(s->get()) + " (expected one of: " + e.names() + ")");
}

void depth_from(const toml::node& n, const std::string& key, const DepthRef& d) {
  if (const auto* text = n.as_string()) {
    const auto choice = enum_from_string<DepthChoice>(text->get());
    if (!choice || *choice == DepthChoice::kConstant) {
      fail(key, "unknown value " + quote(text->get()) +
                    " (expected one of: true, desired, or a number > 0)");
    }
    *d.choice = *choice;
    *d.value = 0.0;
  } else if (n.is_integer() || n.is_floating_point()) {
    *d.choice = DepthChoice::kConstant;
    *d.value = number_from(n, key);
  } else {
    fail(key, "must be \"true\", \"desired\" or a number, got " + describe(n));
  }
}

// One value into the field it names.
void read_value(const toml::node& n, const std::string& key, const FieldRef& ref) {
  std::visit(
      [&](auto r) {
        using R = decltype(r);
        if constexpr (std::is_same_v<R, std::string*>) *r = string_from(n, key);
        if constexpr (std::is_same_v<R, int*>) *r = integer_from<int>(n, key);
        if constexpr (std::is_same_v<R, long*>) *r = integer_from<long>(n, key);
        if constexpr (std::is_same_v<R, bool*>) *r = boolean_from(n, key);
        if constexpr (std::is_same_v<R, double*>) *r = number_from(n, key);
        if constexpr (std::is_same_v<R, Eigen::Vector2d*>) *r = vector_from<2>(n, key);
        if constexpr (std::is_same_v<R, Eigen::Vector3d*>) *r = vector_from<3>(n, key);
        if constexpr (std::is_same_v<R, Eigen::Matrix3d*>) *r = matrix_from(n, key);
        if constexpr (std::is_same_v<R, std::optional<Eigen::Vector3d>*>)
          *r = vector_from<3>(n, key);
        if constexpr (std::is_same_v<R, EnumRef>) enum_from(n, key, r);
        if constexpr (std::is_same_v<R, DepthRef>) depth_from(n, key, r);
      },
      ref);
}

// Rejects any key of `table` that `spec` does not list ("<path>.<key>: unknown key (expected
// one of: ...)").
void reject_unknown(const toml::table& table, const std::string& path,
                    const std::vector<std::string_view>& known) {
  for (auto&& [k, v] : table) {
    const std::string_view name = k.str();
    if (std::find(known.begin(), known.end(), name) != known.end()) continue;
    const bool is_table =
        v.is_table() || (v.is_array() && !v.as_array()->empty() && v.is_array_of_tables());
    std::string names;
    for (const auto n : known) names += (names.empty() ? "" : ", ") + std::string(n);
    fail(join(path, name), std::string(is_table ? "unknown table" : "unknown key") +
                               " (expected one of: " + names + ")");
  }
}

std::vector<std::string_view> field_names(const TableSpec& spec) {
  std::vector<std::string_view> names;
  for (const FieldSpec& f : spec.fields) names.push_back(f.name);
  return names;
}

// The entries of an array of tables ([[path]], or an array of inline tables).
std::vector<const toml::table*> entries_of(const toml::node& n, const std::string& key) {
  std::vector<const toml::table*> out;
  const auto* array = n.as_array();
  if (array == nullptr)
    fail(key, "must be an array of tables ([[" + key + "]]), got " + describe(n));
  for (std::size_t i = 0; i < array->size(); ++i) {
    const auto* element = array->get(i);
    if (!element->is_table()) fail(indexed(key, i), "must be a table, got " + describe(*element));
    out.push_back(element->as_table());
  }
  return out;
}

// The keys of `table` (named `path`) into `owner` by `spec`.
void read_table(const toml::table& table, const std::string& path, const TableSpec& spec,
                void* owner) {
  for (const FieldSpec& f : spec.fields) {
    const toml::node* n = table.get(f.name);
    const std::string key = join(path, f.name);
    if (n == nullptr) {
      if (f.required) fail(key, "missing (required)");
      continue;
    }
    if (f.type == FieldType::kTables) {
      const std::vector<const toml::table*> entries = entries_of(*n, key);
      for (std::size_t i = 0; i < entries.size(); ++i) {
        const std::string entry_path = indexed(key, i);
        reject_unknown(*entries[i], entry_path, field_names(*f.entry));
        read_table(*entries[i], entry_path, *f.entry, f.tables.append(owner));
      }
      continue;
    }
    read_value(*n, key, f.ref(owner));
  }
}

}  // namespace

Scenario read_scenario(const toml::table& root) {
  Scenario s;
  const std::vector<TableSpec>& schema = scenario_schema();
  std::vector<std::string_view> top = field_names(schema.front());
  for (std::size_t i = 1; i < schema.size(); ++i) top.push_back(schema[i].path);
  reject_unknown(root, "", top);
  read_table(root, "", schema.front(), schema.front().of(s));
  for (std::size_t i = 1; i < schema.size(); ++i) {
    const TableSpec& section = schema[i];
    const toml::node* n = root.get(section.path);
    if (n == nullptr) continue;
    const std::string path(section.path);
    if (!n->is_table()) fail(path, "must be a table, got " + describe(*n));
    reject_unknown(*n->as_table(), path, field_names(section));
    read_table(*n->as_table(), path, section, section.of(s));
  }
  return s;
}

}  // namespace slvs::inline scenario
