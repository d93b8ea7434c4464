// libFuzzer harness: A certificate (check_certificate with small depths).
// The entry point and its contract: tests/fuzz/fuzz_inputs.hpp. Run by scripts/fuzz.sh.
#include <cstddef>
#include <cstdint>

#include "fuzz_inputs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return slvs::fuzz::run_fuzz_input(&slvs::fuzz::certificate, data, size);
}
