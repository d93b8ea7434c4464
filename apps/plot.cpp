#include "plot.hpp"

#include <cstdlib>

#include <slvs/io/output_files.hpp>
#include <slvs/io/plot_script.hpp>

namespace slvs::cli {

std::string plot_interpreter() {
  const char* env = std::getenv("SLVS_PYTHON");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string("/usr/bin/python3");
}

void plot_trajectory(const std::filesystem::path& csv, const std::filesystem::path& png,
                     const std::string& title) {
  try {
    run_plot_script(plot_interpreter(), plot_script(), {csv.string(), png.string(), title}, png);
  } catch (const OutputError& e) {
    throw CliError(e.what());
  }
}

}  // namespace slvs::cli
