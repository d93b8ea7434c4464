// ScenarioKey (scenario_key.hpp), and scenario_number / with_scenario_number
// (scenario_toml.hpp) on it.
#include <slvs/scenario/scenario_key.hpp>

#include <cmath>
#include <limits>

#include <slvs/scenario/scenario_fields.hpp>
#include <slvs/scenario/scenario_path.hpp>
#include <slvs/scenario/scenario_text.hpp>
#include <slvs/scenario/scenario_toml.hpp>

namespace slvs::inline scenario {
namespace {

// "a+b+c" -> {"a", "b", "c"} (linked keys); a plain key -> {key}.
std::vector<std::string_view> linked_keys(std::string_view key) {
  std::vector<std::string_view> keys;
  for (;;) {
    const auto plus = key.find('+');
    keys.push_back(key.substr(0, plus));
    if (plus == std::string_view::npos) break;
    key.remove_prefix(plus + 1);
  }
  return keys;
}

// The element indices a field of this type takes, checked against its fixed size.
void check_element(const std::string& key, const FieldSpec& f, const std::vector<std::size_t>& at) {
  const auto bad = [&](const std::string& why) { fail(key, why); };
  switch (f.type) {
    case FieldType::kString:
    case FieldType::kEnum:
    case FieldType::kBoolean:
    case FieldType::kTables:
      bad("not a numeric key");
      return;
    case FieldType::kInteger:
    case FieldType::kNumber:
    case FieldType::kDepth:
      if (!at.empty()) bad("is a number, not an array");
      return;
    case FieldType::kMatrix:
      if (at.size() != 2) bad("is a 3x3 matrix; select an element, e.g. surface.Q[0][1]");
      if (at[0] >= 3 || at[1] >= 3) bad("index out of range (3x3 matrix)");
      return;
    case FieldType::kVector:
    case FieldType::kOptionalVector: {
      const std::size_t size = std::size_t(f.length);
      if (at.size() != 1) {
        const std::size_t dot = key.rfind('.');
        const std::string base = key.substr(0, key.find('[', dot == std::string::npos ? 0 : dot));
        bad("is an array of " + std::to_string(size) + " numbers; select an element, e.g. " +
            indexed(base, 0));
      }
      if (at[0] >= size)
        bad("index " + std::to_string(at[0]) + " out of range (" + std::to_string(size) +
            " elements)");
      return;
    }
  }
}

}  // namespace

struct ScenarioKey::Slot {
  double* real = nullptr;
  int* int_value = nullptr;
  long* long_value = nullptr;
  DepthRef depth;
};

ScenarioKey::Part ScenarioKey::resolve(std::string_view key_text) {
  Part part;
  part.text = std::string(key_text);
  const std::string& key = part.text;
  const std::vector<PathSegment> path = parse_key_path(key_text, key);
  const auto bad = [&](const std::string& why) { fail(key, why); };
  const TableSpec* section = find_section(path[0].name);
  if (path.size() == 1) {
    if (path[0].name == "name" && path[0].indices.empty()) bad("not a numeric key");
    if (section != nullptr) bad("is a table, not a number");
    bad("unknown key");
  }
  if (section == nullptr) bad("unknown key");
  if (!path[0].indices.empty()) bad(quote(path[0].name) + " is not an array");
  part.section = section;
  const PathSegment& member = path[1];
  part.field = find_field(*section, member.name);
  const PathSegment* last = &member;
  const FieldSpec* numeric = part.field;
  if (part.field != nullptr && part.field->type == FieldType::kTables) {
    // An entry of an array of tables: section.name[i].key.
    const std::string example = std::string(part.field->entry->path) + "[0]." +
                                std::string(part.field->entry->fields.front().name) + "[0]";
    if (member.indices.size() != 1) bad("select one entry and one of its keys, e.g. " + example);
    if (path.size() != 3) bad("expected a key of the entry, e.g. " + example);
    part.entry = member.indices[0];
    last = &path[2];
    part.entry_field = find_field(*part.field->entry, last->name);
    numeric = part.entry_field;
  } else if (path.size() != 2) {
    bad("unknown key");
  }
  if (numeric == nullptr) bad("unknown key");
  part.element = last->indices;
  check_element(key, *numeric, part.element);
  return part;
}

ScenarioKey::ScenarioKey(std::string_view text) : text_(text) {
  for (const std::string_view k : linked_keys(text)) parts_.push_back(resolve(k));
}

ScenarioKey::Slot ScenarioKey::slot(const Part& p, Scenario& s) {
  void* owner = p.section->of(s);
  const FieldSpec* f = p.field;
  if (p.entry) {
    const std::size_t count = f->tables.size(owner);
    if (*p.entry >= count)
      fail(p.text, "index " + std::to_string(*p.entry) + " out of range (" + std::to_string(count) +
                       " entries)");
    owner = f->tables.at(owner, *p.entry);
    f = p.entry_field;
  }
  Slot out;
  const std::vector<std::size_t>& at = p.element;
  std::visit(
      [&](auto r) {
        using R = decltype(r);
        if constexpr (std::is_same_v<R, double*>) out.real = r;
        if constexpr (std::is_same_v<R, int*>) out.int_value = r;
        if constexpr (std::is_same_v<R, long*>) out.long_value = r;
        if constexpr (std::is_same_v<R, DepthRef>) out.depth = r;
        if constexpr (std::is_same_v<R, Eigen::Vector2d*> || std::is_same_v<R, Eigen::Vector3d*>)
          out.real = &(*r)[Eigen::Index(at[0])];
        if constexpr (std::is_same_v<R, Eigen::Matrix3d*>)
          out.real = &(*r)(Eigen::Index(at[0]), Eigen::Index(at[1]));
        if constexpr (std::is_same_v<R, std::optional<Eigen::Vector3d>*>) {
          if (!r->has_value()) fail(p.text, "is not set in this scenario");
          out.real = &(**r)[Eigen::Index(at[0])];
        }
      },
      f->ref(owner));
  return out;
}

double ScenarioKey::get(const Scenario& s) const {
  // slot only takes addresses; nothing is written through them here.
  Scenario& scenario = const_cast<Scenario&>(s);
  double first = 0.0;
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    const Slot v = slot(parts_[i], scenario);
    double value = 0.0;
    if (v.real != nullptr) {
      value = *v.real;
    } else if (v.int_value != nullptr) {
      value = *v.int_value;
    } else if (v.long_value != nullptr) {
      value = static_cast<double>(*v.long_value);
    } else {
      if (*v.depth.choice != DepthChoice::kConstant)
        fail(parts_[i].text, "is " + quote(to_string(*v.depth.choice)) + ", not a number");
      value = *v.depth.value;
    }
    if (i == 0) {
      first = value;
    } else if (value != first) {
      fail(text_, "linked keys differ in the scenario (" + parts_.front().text + " = " +
                      shortest_number(first) + ", " + parts_[i].text + " = " +
                      shortest_number(value) + ")");
    }
  }
  return first;
}

void ScenarioKey::set(Scenario& s, double value) const {
  for (const Part& p : parts_) set_part(p, s, value);
}

void ScenarioKey::set_part(const Part& p, Scenario& s, double value) {
  const Slot v = slot(p, s);
  const auto integral = [&](double lo, double hi) {
    if (!std::isfinite(value) || value != std::floor(value))
      fail(p.text, "must be an integer, got " + shortest_number(value));
    if (value < lo || value > hi) fail(p.text, "out of range, got " + shortest_number(value));
  };
  if (v.real != nullptr) {
    *v.real = value;
  } else if (v.int_value != nullptr) {
    integral(std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
    *v.int_value = static_cast<int>(value);
  } else if (v.long_value != nullptr) {
    integral(-9.2e18, 9.2e18);
    *v.long_value = static_cast<long>(value);
  } else {
    *v.depth.choice = DepthChoice::kConstant;
    *v.depth.value = value;
  }
}

double scenario_number(const Scenario& s, std::string_view key) {
  return ScenarioKey(key).get(s);
}

Scenario ScenarioKey::with(const Scenario& s, double value) const {
  Scenario out = s;
  for (const Part& p : parts_) {
    set_part(p, out, value);
    validate_scenario(out);
  }
  return out;
}

Scenario with_scenario_number(const Scenario& s, std::string_view key, double value) {
  return ScenarioKey(key).with(s, value);
}

}  // namespace slvs::inline scenario
