// libFuzzer harness: --set overrides, one a line, on the default scenario, and the sweep accessors
// on their keys. The entry point and its contract: tests/fuzz/fuzz_inputs.hpp. Run by
// scripts/fuzz.sh.
#include <cstddef>
#include <cstdint>

#include "fuzz_inputs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return slvs::fuzz::run_fuzz_input(&slvs::fuzz::set_overrides, data, size);
}
