// Shared helpers of the tests that run the `slvs` executable (SLVS_EXECUTABLE) as a user would:
// a private working directory per test, shell quoting, running a command line with its exit code
// and captured stdout/stderr, and small text utilities.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace slvs::testing {

namespace fs = std::filesystem;

// Single-quoted for /bin/sh.
inline std::string sh_quote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

inline std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// Cells of one line split at `sep` (no quoting; a trailing separator gives an empty last cell).
inline std::vector<std::string> split(const std::string& line, char sep = ',') {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, sep)) out.push_back(cell);
  if (!line.empty() && line.back() == sep) out.push_back("");
  return out;
}

inline const std::string& default_scenario_path() {
  static const std::string path = std::string(SLVS_SOURCE_DIR) + "/scenarios/default.toml";
  return path;
}

struct RunResult {
  int exit_code = -1;  // -1 when killed by a signal
  std::string out, err;
};

// A test with its own empty directory dir_ (kept when the test fails, for inspection), in which
// command lines run.
class CliFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name();
    for (char& c : name)
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    dir_ = fs::temp_directory_path() / ("slvs_test_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    if (!HasFailure()) fs::remove_all(dir_, ec);
  }

  // Runs `<prefix> <command line>` (shell syntax) in dir_; `prefix` holds environment
  // assignments or a launcher such as mpirun.
  RunResult run(const std::string& command_line, const std::string& prefix = "") const {
    const fs::path out = dir_ / ".stdout", err = dir_ / ".stderr";
    const std::string command = "cd " + sh_quote(dir_.string()) + " && " + prefix + " " +
                                command_line + " >" + sh_quote(out.string()) + " 2>" +
                                sh_quote(err.string());
    const int status = std::system(command.c_str());
    RunResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_text(out);
    r.err = read_text(err);
    fs::remove(out);
    fs::remove(err);
    return r;
  }

  // Runs `slvs <args>`.
  RunResult slvs(const std::string& args, const std::string& prefix = "") const {
    return run(sh_quote(SLVS_EXECUTABLE) + " " + args, prefix);
  }

  fs::path dir_;
};

}  // namespace slvs::testing
