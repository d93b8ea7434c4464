// Text of scenario keys and values, shared by reading, validation, writing and key access
// (internal to scenario/).
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <string_view>

#include <slvs/scenario/scenario_toml.hpp>

namespace slvs::inline scenario {

// Throws ScenarioError("<key>: <what>").
[[noreturn]] void fail(const std::string& key, const std::string& what);

// Shortest representation that reads back to the same double ("0.5", "1e-08", "nan", "-inf").
std::string shortest_number(double v);

// A TOML float literal (always with a '.' or an exponent, so it reads back as a float).
std::string toml_float(double v);

// "[a, b, c]": TOML floats (toml) or shortest numbers.
template <class Vector>
std::string format_vector(const Vector& v, bool toml) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i > 0) s += ", ";
    s += toml ? toml_float(v[i]) : shortest_number(v[i]);
  }
  return s + "]";
}

// TOML basic string with escapes; also used to quote values in messages.
std::string quote(std::string_view text);

// Line breaks become spaces.
std::string one_line(std::string_view text);

// "path.key" ("key" at the top level).
std::string join(const std::string& path, std::string_view key);

// "key[i]".
std::string indexed(const std::string& key, std::size_t i);

}  // namespace slvs::inline scenario
