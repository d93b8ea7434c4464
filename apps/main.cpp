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

namespace {

constexpr int kErrorExit = 2;

int report_error(std::string message) {
  for (char& c : message)
    if (c == '\n' || c == '\r') c = ' ';
  while (!message.empty() && message.back() == ' ') message.pop_back();
  std::cerr << "slvs: error: " << message << std::endl;
  return kErrorExit;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "slvs: visual servoing with structured light - closed-loop simulation.\n"
      "Run 'slvs <command> --help' for the options of a command; docs/cli.md describes "
      "the outputs.",
      "slvs"};
  app.require_subcommand(1);
  app.fallthrough(false);

  // Every command is defined in its own file and registers itself (command_registry.hpp);
  // listed in name order.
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
    for (const auto& command : registered)
      if (command.subcommand->parsed()) return command.run();
    return report_error("no command given; run 'slvs --help'");
  } catch (const std::exception& e) {
    return report_error(e.what());
  } catch (...) {
    return report_error("unknown error");
  }
}
