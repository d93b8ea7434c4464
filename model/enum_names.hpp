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
// same value; names are pinned by value there and in tests/test_scenario.cpp.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

namespace slvs::inline model {

// The names of an enum whose values are 0, 1, ..., N-1, in that order: the name of value v is
// names[v].
template <class Enum, std::size_t N>
struct EnumNames {
  std::array<const char*, N> names;
  constexpr std::size_t size() const { return N; }
  constexpr const char* operator[](std::size_t i) const { return names[i]; }
};

template <class Enum, std::size_t N>
constexpr EnumNames<Enum, N> names_in_order(const char* const (&names)[N]) {
  EnumNames<Enum, N> table{};
  for (std::size_t i = 0; i < N; ++i) table.names[i] = names[i];
  return table;
}

// An enum with a name table: names_of(Enum{}) is found for it.
template <class Enum>
concept NamedEnum = std::is_enum_v<Enum> && requires {
  names_of(Enum{});
};

// The name of `value`, as written in scenario files and outputs ("unknown" for a value past the
// table's end).
template <NamedEnum Enum>
constexpr const char* to_string(Enum value) {
  const auto table = names_of(value);
  const auto i = static_cast<std::size_t>(value);
  return i < table.size() ? table[i] : "unknown";
}

// The value named `name`, if any (names are case-sensitive).
template <NamedEnum Enum>
constexpr std::optional<Enum> enum_from_string(std::string_view name) {
  const auto table = names_of(Enum{});
  for (std::size_t i = 0; i < table.size(); ++i)
    if (name == table[i]) return static_cast<Enum>(i);
  return std::nullopt;
}

// "a, b, c": the names of Enum, in order.
template <NamedEnum Enum>
std::string enum_names() {
  const auto table = names_of(Enum{});
  std::string out;
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (i > 0) out += ", ";
    out += table[i];
  }
  return out;
}

}  // namespace slvs::inline model
