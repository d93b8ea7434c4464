// scenario_to_toml (scenario_toml.hpp): every key of the schema (scenario_fields.hpp), in its
// order; a table's plain keys first, then its arrays of tables.
#include <slvs/scenario/scenario_fields.hpp>
#include <slvs/scenario/scenario_text.hpp>
#include <slvs/scenario/scenario_toml.hpp>

namespace slvs::inline scenario {
namespace {

// "key = value" for one field ("# key: not set" for an unset optional one).
std::string field_line(std::string_view name, const FieldRef& ref) {
  std::string value;
  bool set = true;
  std::visit(
      [&](auto r) {
        using R = decltype(r);
        if constexpr (std::is_same_v<R, std::string*>) value = quote(*r);
        if constexpr (std::is_same_v<R, EnumRef>) value = quote(r.name(r.value));
        if constexpr (std::is_same_v<R, int*> || std::is_same_v<R, long*>)
          value = std::to_string(*r);
        if constexpr (std::is_same_v<R, bool*>) value = *r ? "true" : "false";
        if constexpr (std::is_same_v<R, double*>) value = toml_float(*r);
        if constexpr (std::is_same_v<R, Eigen::Vector2d*> || std::is_same_v<R, Eigen::Vector3d*>)
          value = format_vector(*r, true);
        if constexpr (std::is_same_v<R, std::optional<Eigen::Vector3d>*>) {
          set = r->has_value();
          if (set) value = format_vector(**r, true);
        }
        if constexpr (std::is_same_v<R, Eigen::Matrix3d*>) {
          value = "[";
          for (int i = 0; i < 3; ++i)
            value += (i ? ", " : "") + format_vector(Eigen::Vector3d(r->row(i).transpose()), true);
          value += "]";
        }
        if constexpr (std::is_same_v<R, DepthRef>)
          value = *r.choice == DepthChoice::kConstant ? toml_float(*r.value)
                                                      : quote(to_string(*r.choice));
      },
      ref);
  if (!set) return "# " + std::string(name) + ": not set\n";
  return std::string(name) + " = " + value + "\n";
}

// The plain keys of `spec` on `owner`, then each entry of its arrays of tables.
void write_table(std::string& out, const std::string& path, const TableSpec& spec, void* owner) {
  for (const FieldSpec& f : spec.fields)
    if (f.type != FieldType::kTables) out += field_line(f.name, f.ref(owner));
  for (const FieldSpec& f : spec.fields) {
    if (f.type != FieldType::kTables) continue;
    const std::string key = join(path, f.name);
    for (std::size_t i = 0; i < f.tables.size(owner); ++i) {
      out += "\n[[" + key + "]]\n";
      write_table(out, key, *f.entry, f.tables.at(owner, i));
    }
  }
}

}  // namespace

std::string scenario_to_toml(const Scenario& scenario) {
  // The schema's accessors take a mutable scenario; nothing is written through them here.
  Scenario& s = const_cast<Scenario&>(scenario);
  std::string out = "# slvs scenario (every key written; see docs/scenario.md)\n";
  for (const TableSpec& section : scenario_schema()) {
    if (!section.path.empty()) out += "\n[" + std::string(section.path) + "]\n";
    write_table(out, std::string(section.path), section, section.of(s));
  }
  return out;
}

}  // namespace slvs::inline scenario
