// slvs: command-line front end of the simulator (docs/cli.md).
//
// Exit codes: 0 success (including runs that stop without converging: the summary says why),
// 2 any error (usage, scenario, servo system, output, plot), reported as one stderr line
// "slvs: error: <message>". --help prints to stdout and exits 0.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <exception>
#include <iostream>
#include <string>

#include "command_registry.hpp"
#include "commands.hpp"

namespace {

constexpr int kErrorExit = 2;

int report_error(std::string message) {
  for (char& c : message)
    if (c == '\n' || c == '\r') c = ' ';
  while (!message.empty() && message.back() == ' ') message.pop_back();
  std::cerr << "slvs: error: " << message << std::endl;
  return kErrorExit;
}

using slvs::cli::add_set_option;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "slvs: visual servoing with structured light - closed-loop simulation.\n"
      "Run 'slvs <command> --help' for the options of a command; docs/cli.md describes "
      "the outputs.",
      "slvs"};
  app.require_subcommand(1);
  app.fallthrough(false);

  slvs::cli::RunOptions run;
  std::string scenario_file;
  std::string out;
  std::string plot_dir;
  bool print_script = false;

  CLI::App* demo = app.add_subcommand(
      "demo",
      "Simulate the embedded default scenario (scenarios/default.toml) and write trajectory.csv, "
      "summary.json, scenario.toml and plot.png");
  CLI::Option* demo_out = demo->add_option("--out", out, "Output directory (replaced on success)")
                              ->type_name("DIR")
                              ->default_str("results/demo");
  add_set_option(*demo, run.overrides);

  CLI::App* simulate = app.add_subcommand(
      "simulate", "Simulate a scenario file and write trajectory.csv, summary.json, scenario.toml");
  simulate->add_option("--scenario", scenario_file, "Scenario file (TOML)")
      ->type_name("FILE")
      ->required();
  CLI::Option* simulate_out =
      simulate->add_option("--out", out, "Output directory (replaced on success)")
          ->type_name("DIR")
          ->default_str("results/<scenario name>");
  add_set_option(*simulate, run.overrides);
  simulate->add_flag("--planar", run.planar,
                     "Use the reduced planar plant (true plane in the camera frame) instead of the "
                     "full camera pose; laser features on a plane only");
  simulate->add_flag("--plot", run.plot, "Also write plot.png (needs Python 3 with matplotlib)");

  CLI::App* features = app.add_subcommand(
      "features",
      "Print the features, error, interaction matrices and spots at the scenario's initial pose "
      "as JSON");
  features->add_option("--scenario", scenario_file, "Scenario file (TOML)")
      ->type_name("FILE")
      ->required();
  add_set_option(*features, run.overrides);

  CLI::App* plot = app.add_subcommand(
      "plot", "Write DIR/plot.png from DIR/trajectory.csv (an output directory of demo/simulate)");
  plot->add_option("dir", plot_dir, "Output directory holding trajectory.csv")->type_name("DIR");
  plot->add_flag("--print-script", print_script,
                 "Print the embedded matplotlib script instead (apps/plot_trajectory.py)");
  // Commands defined in their own files (command_registry.hpp), in name order.
  auto entries = slvs::cli::command_entries();
  std::sort(entries.begin(), entries.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  std::vector<slvs::cli::RegisteredCommand> registered;
  for (const auto& entry : entries) registered.push_back(entry.setup(app));

  app.footer(
      "Plots run $SLVS_PYTHON (default /usr/bin/python3), which needs matplotlib.\n"
      "Exit codes: 0 success (also for runs that stop without converging), 2 error.");

  // "slvs bogus": CLI11 would only say that a subcommand is required.
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
      known = known || sub->get_name() == argv[1];
    }
    if (!known)
      return report_error(std::string("unknown command '") + argv[1] +
                          "' (expected one of: " + names + ")");
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    return report_error(e.what());
  }

  try {
    if (demo_out->count() > 0 || simulate_out->count() > 0) run.out = out;
    if (demo->parsed()) return slvs::cli::run_demo(run);
    if (simulate->parsed()) return slvs::cli::run_simulate(scenario_file, run);
    if (features->parsed()) return slvs::cli::run_features(scenario_file, run.overrides);
    if (plot->parsed()) return slvs::cli::run_plot(plot_dir, print_script);
    for (const auto& command : registered)
      if (command.subcommand->parsed()) return command.run();
    return report_error("no command given; run 'slvs --help'");
  } catch (const std::exception& e) {
    return report_error(e.what());
  } catch (...) {
    return report_error("unknown error");
  }
}
