// Closed vocabularies: each value of an enum with the name it has in scenario files and outputs.
// The names are given once, by a names_of overload declared right after the enum, in the enum's
// declaration order (the enumerators take the default values 0, 1, 2, ...):
//   enum class SpotStatus { kVisible, kMissesSurface, ... };
//   constexpr auto names_of(SpotStatus) {
//     return names_in_order<SpotStatus>({"visible", "misses_surface", ...});
//   }
// Found by argument-dependent lookup, it gives every such enum to_string(value) and the reverse,
// enum_from_string<Enum>(name) (reading a CSV cell or a scenario value back).
// tests/test_enum_names.cpp checks every table: one name per value, distinct, read back to the
// same value.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

namespace slvs::inline model {

template <class Enum>
struct EnumName {
  Enum value{};
  const char* name = "";
};

// The table of an enum whose values are 0, 1, ..., N-1, from its names in that order.
template <class Enum, std::size_t N>
constexpr std::array<EnumName<Enum>, N> names_in_order(const char* const (&names)[N]) {
  std::array<EnumName<Enum>, N> table{};
  for (std::size_t i = 0; i < N; ++i) table[i] = {static_cast<Enum>(i), names[i]};
  return table;
}

// An enum with a name table: names_of(Enum{}) is found for it.
template <class Enum>
concept NamedEnum = std::is_enum_v<Enum> && requires {
  names_of(Enum{});
};

// The name of `value` in `table` ("unknown" when absent: a value past the table's end).
template <class Enum, std::size_t N>
constexpr const char* name_in(const std::array<EnumName<Enum>, N>& table, Enum value) {
  for (const EnumName<Enum>& entry : table)
    if (entry.value == value) return entry.name;
  return "unknown";
}

// The value named `name` in `table`, if any.
template <class Enum, std::size_t N>
constexpr std::optional<Enum> value_named(const std::array<EnumName<Enum>, N>& table,
                                          std::string_view name) {
  for (const EnumName<Enum>& entry : table)
    if (name == entry.name) return entry.value;
  return std::nullopt;
}

// The name of `value`, as written in scenario files and outputs.
template <NamedEnum Enum>
constexpr const char* to_string(Enum value) {
  return name_in(names_of(value), value);
}

// The value named `name`, if any (names are case-sensitive).
template <NamedEnum Enum>
constexpr std::optional<Enum> enum_from_string(std::string_view name) {
  return value_named(names_of(Enum{}), name);
}

// "a, b, c": the names of Enum, in table order.
template <NamedEnum Enum>
std::string enum_names() {
  std::string out;
  for (const EnumName<Enum>& entry : names_of(Enum{})) {
    if (entry.value != Enum{}) out += ", ";
    out += entry.name;
  }
  return out;
}

}  // namespace slvs::inline model
