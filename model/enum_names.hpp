// Closed vocabularies: each value of an enum with the name it has in scenario files and outputs,
// in one table per enum, declared next to the enum:
//   inline constexpr EnumName<StopReason> kStopReasonNames[] = {{StopReason::kNone, ""}, ...};
// to_string(value) and the reverse (reading a CSV cell or a scenario value back) both use it, so
// a name is spelled once.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace slvs::inline model {

template <class Enum>
struct EnumName {
  Enum value;
  const char* name;
};

// The name of `value` in `table` ("unknown" when absent: a table that misses a value).
template <class Enum, std::size_t N>
constexpr const char* name_in(const EnumName<Enum> (&table)[N], Enum value) {
  for (const EnumName<Enum>& entry : table)
    if (entry.value == value) return entry.name;
  return "unknown";
}

// The value named `name` in `table`, if any.
template <class Enum, std::size_t N>
constexpr std::optional<Enum> value_named(const EnumName<Enum> (&table)[N], std::string_view name) {
  for (const EnumName<Enum>& entry : table)
    if (name == entry.name) return entry.value;
  return std::nullopt;
}

// "a, b, c": the names of `table`, in order.
template <class Enum, std::size_t N>
std::string names_in(const EnumName<Enum> (&table)[N]) {
  std::string out;
  for (const EnumName<Enum>& entry : table) {
    if (!out.empty()) out += ", ";
    out += entry.name;
  }
  return out;
}

}  // namespace slvs::inline model
