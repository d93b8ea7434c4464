// Every fuzzing input kept in the repository, fed to the entry point of its harness in the normal
// build: the seed corpora (tests/fuzz/corpus/<harness>/) and the inputs that once crashed or
// broke a property (tests/fuzz/regressions/<harness>/, described in docs/testing.md). Each must
// return or throw a std::exception (tests/fuzz/fuzz_inputs.hpp states the contract); a crash,
// a non-std exception or a broken round trip fails the input's own test.
#include "fuzz/fuzz_inputs.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

namespace slvs {
namespace {

namespace fs = std::filesystem;

const fs::path kFuzzDir = fs::path(SLVS_SOURCE_DIR) / "tests" / "fuzz";
const char* const kHarnesses[] = {"scenario", "set", "certificate"};

struct FuzzFile {
  std::string harness;  // scenario, set or certificate
  std::string kind;     // corpus or regressions
  fs::path path;
};

// gtest prints the parameter of a failing test: the path.
void PrintTo(const FuzzFile& f, std::ostream* os) {
  *os << f.path;
}

std::vector<FuzzFile> fuzz_files() {
  std::vector<FuzzFile> files;
  for (const char* harness : kHarnesses) {
    for (const char* kind : {"corpus", "regressions"}) {
      const fs::path dir = kFuzzDir / kind / harness;
      if (!fs::is_directory(dir)) continue;
      std::vector<fs::path> paths;
      for (const auto& entry : fs::directory_iterator(dir)) {
        if (entry.is_regular_file()) paths.push_back(entry.path());
      }
      std::sort(paths.begin(), paths.end());
      for (const auto& p : paths) files.push_back({harness, kind, p});
    }
  }
  return files;
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// "scenario_corpus_default_toml": a valid test name for the file.
std::string test_name(const FuzzFile& f) {
  std::string name = f.harness + "_" + f.kind + "_" + f.path.filename().string();
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

class FuzzInput : public ::testing::TestWithParam<FuzzFile> {};

TEST_P(FuzzInput, ReturnsOrThrowsStdException) {
  const FuzzFile& f = GetParam();
  const std::string bytes = read_bytes(f.path);
  void (*entry)(std::string_view) = f.harness == "scenario" ? &fuzz::scenario_text
                                    : f.harness == "set"    ? &fuzz::set_overrides
                                                            : &fuzz::certificate;
  try {
    entry(bytes);
    SUCCEED() << f.path << ": accepted";
  } catch (const std::exception& e) {
    // The expected outcome for malformed input: one line naming the cause.
    EXPECT_NE(std::string(e.what()), "") << f.path << ": an exception without a message";
  } catch (const fuzz::OracleViolation& v) {
    ADD_FAILURE() << f.path << ": " << v.what;
  } catch (...) {
    ADD_FAILURE() << f.path << ": threw an exception not derived from std::exception";
  }
}

INSTANTIATE_TEST_SUITE_P(Files, FuzzInput, ::testing::ValuesIn(fuzz_files()),
                         [](const ::testing::TestParamInfo<FuzzFile>& info) {
                           return test_name(info.param);
                         });

// The parameterised test above runs nothing when no file is found: each harness has seeds.
TEST(FuzzInputs, EveryHarnessHasASeedCorpus) {
  const std::vector<FuzzFile> files = fuzz_files();
  for (const char* harness : kHarnesses) {
    const auto seeds = std::count_if(files.begin(), files.end(), [&](const FuzzFile& f) {
      return f.harness == harness && f.kind == "corpus";
    });
    EXPECT_GE(seeds, 2) << harness;
  }
}

// tests/fuzz/regressions/certificate/six_parameters.json lists six parameters (the same key
// repeated): the checker's models hold 3 states + 5 parameters (kMaxDim = 8), and it wrote past
// them (ASan: stack-buffer-overflow in AutoDiffScalar's constructor, interval_servo_models.hpp
// subdivided_stage, from check_certificate.cpp compute_stage). A Release build may not crash, so
// the expected answer is asserted too: such a certificate is refused with a message. This test
// fails until the checker refuses it (docs/testing.md).
TEST(CertificateRegressions, MoreParametersThanTheModelsHoldAreRefused) {
  const std::string text =
      read_bytes(kFuzzDir / "regressions" / "certificate" / "six_parameters.json");
  ASSERT_FALSE(text.empty());
  EXPECT_THROW((void)check_certificate(text, fuzz::small_check_options()), std::exception);
}

// tests/fuzz/regressions/certificate/duplicate_parameter_key.json is the genuine seed
// certificate (errors.fx_scale in [0.999, 1.001]) with a first parameter errors.fx_scale in
// [0.5, 1.5] added to every box: the checker maps both to one slot, the later wins, and it passes
// a certificate whose parameter list claims [0.5, 1.5]. Not a crash; a false "passed". The
// expected answer is a refusal (a key listed twice). This test fails until the checker refuses it.
TEST(CertificateRegressions, AParameterKeyListedTwiceIsRefused) {
  const std::string text =
      read_bytes(kFuzzDir / "regressions" / "certificate" / "duplicate_parameter_key.json");
  ASSERT_FALSE(text.empty());
  EXPECT_THROW((void)check_certificate(text, fuzz::small_check_options()), std::exception);
}

}  // namespace
}  // namespace slvs
