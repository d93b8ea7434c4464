// Subcommands defined in their own files register themselves here, so that adding a command
// does not touch main.cpp:
//
//   static const slvs::cli::CommandRegistration kSweep("sweep", [](CLI::App& app) {
//     auto options = std::make_shared<SweepCliOptions>();
//     CLI::App* sub = app.add_subcommand("sweep", "...");
//     sub->add_option(...);
//     return slvs::cli::RegisteredCommand{sub, [options] { return run_sweep(*options); }};
//   });
//
// The runner is called when its subcommand was parsed; it returns the exit code and throws on
// errors, which main() reports as one line with exit code 2.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace slvs::cli {

struct RegisteredCommand {
  CLI::App* subcommand = nullptr;
  std::function<int()> run;
};

using CommandSetup = std::function<RegisteredCommand(CLI::App&)>;

struct CommandEntry {
  std::string name;
  CommandSetup setup;
};

inline std::vector<CommandEntry>& command_entries() {
  static std::vector<CommandEntry> entries;
  return entries;
}

struct CommandRegistration {
  CommandRegistration(std::string name, CommandSetup setup) {
    command_entries().push_back({std::move(name), std::move(setup)});
  }
};

// --set KEY=VALUE, shared by every command that reads a scenario.
inline void add_set_option(CLI::App& command, std::vector<std::string>& overrides) {
  command
      .add_option("--set", overrides,
                  "Override scenario keys, TOML value syntax; repeatable, applied in order (later "
                  "wins), e.g. --set task.desired_depth=0.5 --set 'simulation.mode=\"discrete\"'")
      ->type_name("KEY=VALUE")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

}  // namespace slvs::cli
