// Helpers shared by the coded structured-light tests (test_time_code, test_scan, test_projector,
// test_pattern_render).
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

namespace slvs::testing {

// The message of the std::invalid_argument `f` throws, "" when it throws nothing (any other
// exception escapes and fails the test).
inline std::string invalid_argument_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace slvs::testing
