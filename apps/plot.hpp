// plot.png: the embedded matplotlib script (a copy of apps/plot_trajectory.py) run by an external
// Python interpreter, $SLVS_PYTHON if set, else /usr/bin/python3.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace slvs::cli {

// A failure the user must fix (bad interpreter, missing matplotlib...). One-line message.
class CliError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The embedded script, byte for byte apps/plot_trajectory.py (embedded at build time).
std::string_view plot_script();

// The interpreter that runs it.
std::string plot_interpreter();

// Runs the script on a trajectory.csv and writes the PNG (any file name: the format is fixed).
// Throws CliError ("plot: ...") when the interpreter cannot be run, cannot import matplotlib or
// fails, or when no PNG was written.
void plot_trajectory(const std::filesystem::path& csv, const std::filesystem::path& png,
                     const std::string& title);

}  // namespace slvs::cli
