// slvs plot DIR: (re)writes DIR/plot.png from DIR/trajectory.csv (an output directory of demo or
// simulate) with the embedded matplotlib script; --print-script prints that script instead.
#include <filesystem>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include <slvs/io/output_files.hpp>

#include "command_registry.hpp"
#include "plot.hpp"
#include "simulation_study.hpp"

namespace slvs::cli {
namespace {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

struct PlotCli {
  std::string directory;
  bool print_script = false;
};

int run(const PlotCli& cli) {
  const std::string& directory = cli.directory;
  if (cli.print_script) {
    std::cout << plot_script() << std::flush;
    return 0;
  }
  if (directory.empty()) throw CliError("plot: give an output directory (or --print-script)");
  const fs::path dir(directory);
  const fs::path csv = dir / "trajectory.csv";
  std::error_code ec;
  if (!fs::is_regular_file(csv, ec))
    throw CliError("plot: no trajectory.csv in '" + directory + "'");
  std::string title = dir.filename().string();
  if (fs::is_regular_file(dir / "summary.json", ec)) {
    const json summary = json::parse(read_text_file(dir / "summary.json"), nullptr, false);
    if (summary.is_object()) title = plot_title(summary);
  }
  // DIR/plot.png is replaced only when slvs wrote it (listed in DIR's marker); a new one is
  // listed there.
  const fs::path png = dir / "plot.png";
  if (const std::string refusal = output_file_refusal(dir, "plot.png"); !refusal.empty())
    throw CliError("plot: '" + png.string() + "' " + refusal);
  const fs::path tmp = create_temporary_file(png);
  try {
    plot_trajectory(csv, tmp, title);
    install_output_file(dir, "plot.png", tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  std::cout << "wrote " << png.string() << "\n";
  return 0;
}

const Command<PlotCli> kPlot(
    "plot", "Write DIR/plot.png from DIR/trajectory.csv (an output directory of demo/simulate)",
    [](CLI::App* sub, PlotCli* cli) {
      sub->add_option("dir", cli->directory, "Output directory holding trajectory.csv")
          ->type_name("DIR");
      sub->add_flag("--print-script", cli->print_script,
                    "Print the embedded matplotlib script instead (apps/plot_trajectory.py)");
    },
    [](PlotCli* cli) { return run(*cli); });

}  // namespace
}  // namespace slvs::cli
