// The fuzzed entry points, one function per harness, shared by the libFuzzer harnesses
// (tests/fuzz/fuzz_*.cpp) and the regression test of the normal suite
// (tests/test_fuzz_regressions.cpp), so both feed an input to exactly the same code.
//
// Contract checked on every input: each function returns normally or throws an exception derived
// from std::exception (malformed input; the CLI turns it into exit 2). A crash, a sanitizer
// report, std::terminate, abort, or any other exception is a bug. OracleViolation (not a
// std::exception) is thrown when an input breaks a documented property that is checked besides
// (the scenario round trip below).
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include <slvs/checker/check_certificate.hpp>
#include <slvs/scenario/scenario_toml.hpp>

namespace slvs::fuzz {

struct OracleViolation {
  std::string what;
};

// A scenario file: parse_scenario(text). When it parses, the documented round trip is checked:
// the written scenario reads back, and writing it again gives the same text (scenario_to_toml is
// a fixpoint after one parse), else OracleViolation.
inline void scenario_text(std::string_view text) {
  const Scenario parsed = parse_scenario(text, {}, "fuzz");
  const std::string written = scenario_to_toml(parsed);
  std::string rewritten;
  try {
    rewritten = scenario_to_toml(parse_scenario(written, {}, "round-trip"));
  } catch (const std::exception& e) {
    throw OracleViolation{std::string("the written scenario does not read back: ") + e.what() +
                          "\n" + written};
  }
  if (rewritten != written) {
    throw OracleViolation{"scenario_to_toml(parse_scenario(scenario_to_toml(s))) differs:\n" +
                          written + "\n---\n" + rewritten};
  }
}

// --set overrides: every line of text is one "key=value" override, applied in order to the
// default scenario (parse_scenario(default_scenario_toml(), lines)). When that parses, each
// override's key also goes through the sweep accessors (--param), scenario_number(s, key) and
// with_scenario_number(s, key, 0.5); their errors are std::exceptions too.
inline void set_overrides(std::string_view text) {
  constexpr std::size_t kMaxOverrides = 16;
  std::vector<std::string> overrides;
  while (!text.empty() && overrides.size() < kMaxOverrides) {
    const std::size_t end = text.find('\n');
    overrides.emplace_back(text.substr(0, end));
    text.remove_prefix(end == std::string_view::npos ? text.size() : end + 1);
  }
  const Scenario s = parse_scenario(default_scenario_toml(), overrides, "default");
  for (const std::string& o : overrides) {
    const std::string key = o.substr(0, o.find('='));
    try {
      (void)scenario_number(s, key);
    } catch (const std::exception&) {
    }
    try {
      (void)with_scenario_number(s, key, 0.5);
    } catch (const std::exception&) {
    }
  }
}

// A certificate: check_certificate(text) with no bisection and one thread, so that a well-formed
// certificate is checked quickly: every leaf's claim is evaluated once (the verdict is not
// asserted: mutated certificates fail their checks, which is a normal result).
inline CheckOptions small_check_options() {
  CheckOptions o;
  o.max_depth = 0;
  o.max_local_depth = 0;
  o.stage_subdivisions = 1;
  o.threads = 1;
  o.progress = false;
  o.max_failures = 3;
  o.stop_at_first_failure = false;  // true would skip every leaf after a structural failure
  return o;
}

inline void certificate(std::string_view text) {
  (void)check_certificate(std::string(text), small_check_options());
}

// libFuzzer's LLVMFuzzerTestOneInput body: runs entry on the bytes; a std::exception is a normal
// outcome, an OracleViolation is printed and aborts (so libFuzzer keeps the input), anything else
// escapes and terminates (likewise kept).
inline int run_fuzz_input(void (*entry)(std::string_view), const std::uint8_t* data,
                          std::size_t size) {
  try {
    entry(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const std::exception&) {
  } catch (const OracleViolation& v) {
    std::fprintf(stderr, "oracle violation: %s\n", v.what.c_str());
    std::abort();
  }
  return 0;
}

}  // namespace slvs::fuzz
