// Shared helpers of the tests that run the `slvs` executable (SLVS_EXECUTABLE) as a user would:
// a private working directory per test, shell quoting, running a command line with its exit code
// and captured stdout/stderr, starting one without a shell (to see the signal that ended it),
// small text utilities, and the checks the command tests share (a PNG file, a one-line error,
// the outputs of a study, the entries and staging leftovers of the working directory).
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <utility>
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

// Number of '\n' in a file (0 when it does not exist).
inline std::size_t count_lines(const fs::path& p) {
  const std::string text = read_text(p);
  return std::size_t(std::count(text.begin(), text.end(), '\n'));
}

// Starts `slvs <args>` (no shell) in `dir` with the extra environment variables `env`, stdout and
// stderr to dir/bg.out and dir/bg.err, and returns its pid. The child inherits the file
// descriptors that are not close-on-exec.
inline pid_t start_slvs(const fs::path& dir, const std::vector<std::string>& args,
                        const std::vector<std::pair<std::string, std::string>>& env = {}) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(dir.c_str()) != 0) ::_exit(126);
    const int out = ::open("bg.out", O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open("bg.err", O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, STDOUT_FILENO);
    ::dup2(err, STDERR_FILENO);
    for (const auto& [name, value] : env) ::setenv(name.c_str(), value.c_str(), 1);
    std::vector<char*> argv{const_cast<char*>(SLVS_EXECUTABLE)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(SLVS_EXECUTABLE, argv.data());
    ::_exit(127);
  }
  return pid;
}

// The wait status of a child (waitpid).
inline int wait_for(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

// Runs `slvs <args>` as start_slvs does and waits: its wait status.
inline int run_slvs(const fs::path& dir, const std::vector<std::string>& args,
                    const std::vector<std::pair<std::string, std::string>>& env = {}) {
  return wait_for(start_slvs(dir, args, env));
}

inline bool killed_by(int status, int signal) {
  return WIFSIGNALED(status) && WTERMSIG(status) == signal;
}

inline const std::string& default_scenario_path() {
  static const std::string path = std::string(SLVS_SOURCE_DIR) + "/scenarios/default.toml";
  return path;
}

struct RunResult {
  int exit_code = -1;  // -1 when killed by a signal
  std::string out, err;
};

// The file starts with the PNG signature.
inline void expect_png(const fs::path& p) {
  const std::string png = read_text(p);
  ASSERT_GE(png.size(), 8u) << p;
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << p;
}

// Exit 2 and one stderr line "slvs: error: ..." containing every string of `what`.
inline void expect_error_line(const RunResult& r, const std::vector<std::string>& what) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const auto err = lines(r.err);
  ASSERT_EQ(err.size(), 1u) << r.err;
  EXPECT_EQ(err[0].rfind("slvs: error: ", 0), 0u) << err[0];
  for (const std::string& w : what)
    EXPECT_NE(err[0].find(w), std::string::npos) << "expected '" << w << "' in: " << err[0];
}

inline void expect_error_line(const RunResult& r, const std::string& what) {
  expect_error_line(r, std::vector<std::string>{what});
}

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

  // Each of `names` is a regular file in dir_ / sub.
  void expect_files(const fs::path& sub, const std::vector<std::string>& names) const {
    for (const std::string& name : names)
      EXPECT_TRUE(fs::is_regular_file(dir_ / sub / name)) << sub / name;
  }

  // The rows of dir_ / out / <study>.csv, once the study's outputs are checked: <study>.csv,
  // summary.json, scenario.toml and the plot <study>.png.
  std::vector<std::string> study_rows(const fs::path& out, const std::string& study) const {
    expect_files(out, {study + ".csv", "summary.json", "scenario.toml", study + ".png"});
    expect_png(dir_ / out / (study + ".png"));
    return lines(read_text(dir_ / out / (study + ".csv")));
  }

  // The names in dir_ (not below it), except those in `keep`.
  std::vector<std::string> entries(const std::set<std::string>& keep = {}) const {
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(dir_))
      if (!keep.count(e.path().filename().string())) found.push_back(e.path().filename().string());
    return found;
  }

  // The paths below dir_ whose names mark staging leftovers (".tmp-", ".old-").
  std::vector<std::string> leftovers() const {
    std::vector<std::string> found;
    for (const auto& e : fs::recursive_directory_iterator(dir_)) {
      const std::string name = e.path().filename().string();
      if (name.find(".tmp-") != std::string::npos || name.find(".old-") != std::string::npos)
        found.push_back(e.path().string());
    }
    return found;
  }

  // For each (args, what) of `cases`, `slvs <command> <args> --out X` fails cleanly: one error
  // line containing `what` (expect_error_line), nothing on stdout, nothing left in dir_.
  void expect_each_fails_cleanly(
      const std::string& command,
      const std::vector<std::pair<std::string, std::string>>& cases) const {
    for (const auto& [args, what] : cases) {
      SCOPED_TRACE(args);
      const RunResult r = slvs(command + " " + args + " --out X");
      expect_error_line(r, what);
      EXPECT_TRUE(r.out.empty()) << r.out;
      EXPECT_EQ(entries(), std::vector<std::string>{});  // no X, no X.partial
    }
  }

  // The JSON file dir_ / p.
  nlohmann::json read_json(const fs::path& p) const {
    return nlohmann::json::parse(read_text(dir_ / p));
  }

  fs::path dir_;
};

}  // namespace slvs::testing
