// scenario_keys_markdown (scenario_fields.hpp): the key tables of docs/scenario.md, from the
// schema and the struct's defaults.
#include <slvs/scenario/scenario_fields.hpp>
#include <slvs/scenario/scenario_text.hpp>
#include <slvs/scenario/scenario_toml.hpp>

namespace slvs::inline scenario {
namespace {

std::string type_text(const FieldSpec& f) {
  switch (f.type) {
    case FieldType::kString:
    case FieldType::kEnum:
      return "string";
    case FieldType::kInteger:
      return "int";
    case FieldType::kBoolean:
      return "bool";
    case FieldType::kNumber:
      return "float";
    case FieldType::kVector:
    case FieldType::kOptionalVector:
      return "[" + std::to_string(f.length) + "]";
    case FieldType::kMatrix:
      return "[[3],[3],[3]]";
    case FieldType::kDepth:
      return "string/float";
    case FieldType::kTables:
      return "[[table]]";
  }
  return "";
}

// The default as the docs show it: `640`, `800.0`, `"cross"`, `[0, 0, 1]`, zeros, unset, none.
std::string default_text(const FieldSpec& f, void* owner) {
  if (f.required) return "required";
  if (f.type == FieldType::kTables) return "none";
  std::string text;
  std::visit(
      [&](auto r) {
        using R = decltype(r);
        if constexpr (std::is_same_v<R, std::string*>) text = "`" + quote(*r) + "`";
        if constexpr (std::is_same_v<R, EnumRef>) text = "`" + quote(r.name(r.value)) + "`";
        if constexpr (std::is_same_v<R, int*> || std::is_same_v<R, long*>)
          text = "`" + std::to_string(*r) + "`";
        if constexpr (std::is_same_v<R, bool*>) text = *r ? "`true`" : "`false`";
        if constexpr (std::is_same_v<R, double*>) text = "`" + toml_float(*r) + "`";
        if constexpr (std::is_same_v<R, Eigen::Vector2d*> || std::is_same_v<R, Eigen::Vector3d*>)
          text = "`" + format_vector(*r, false) + "`";
        if constexpr (std::is_same_v<R, std::optional<Eigen::Vector3d>*>)
          text = r->has_value() ? "`" + format_vector(**r, false) + "`" : "unset";
        if constexpr (std::is_same_v<R, Eigen::Matrix3d*>) {
          if (r->isZero(0.0)) {
            text = "zeros";
          } else {
            text = "`[";
            for (int i = 0; i < 3; ++i)
              text +=
                  (i ? ", " : "") + format_vector(Eigen::Vector3d(r->row(i).transpose()), false);
            text += "]`";
          }
        }
        if constexpr (std::is_same_v<R, DepthRef>)
          text = *r.choice == DepthChoice::kConstant ? "`" + toml_float(*r.value) + "`"
                                                     : "`" + quote(to_string(*r.choice)) + "`";
      },
      f.ref(owner));
  return text;
}

void table_markdown(std::string& out, const TableSpec& spec, void* owner, bool used_by) {
  out += used_by ? "| Key | Type | Default | Unit | Used by | Meaning |\n"
                   "|---|---|---|---|---|---|\n"
                 : "| Key | Type | Default | Unit | Meaning |\n|---|---|---|---|---|\n";
  for (const FieldSpec& f : spec.fields) {
    out += "| `" + std::string(f.name) + "` | " + type_text(f) + " | " + default_text(f, owner) +
           " | " + std::string(f.unit) + " | ";
    if (used_by) out += std::string(f.used_by) + " | ";
    out += std::string(f.doc) + " |\n";
  }
  // The entries of its arrays of tables, each from a default entry.
  for (const FieldSpec& f : spec.fields) {
    if (f.type != FieldType::kTables) continue;
    out += "\n" + std::string(f.entry->heading) + "\n\n";
    table_markdown(out, *f.entry, f.tables.append(owner), false);
  }
}

}  // namespace

std::string scenario_keys_markdown() {
  Scenario defaults;
  std::string out;
  for (const TableSpec& section : scenario_schema()) {
    if (!out.empty()) out += "\n";
    out += "### " + std::string(section.heading) + "\n\n";
    if (!section.intro.empty()) out += std::string(section.intro) + "\n\n";
    bool used_by = false;
    for (const FieldSpec& f : section.fields) used_by = used_by || !f.used_by.empty();
    table_markdown(out, section, section.of(defaults), used_by);
  }
  return out;
}

}  // namespace slvs::inline scenario
