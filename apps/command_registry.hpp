// Subcommands defined in their own files register themselves here (Command<Cli> below), so that
// adding a command does not touch main.cpp. The runner is called when its subcommand was parsed;
// it returns the exit code and throws on errors, which main() reports as one line with exit
// code 2.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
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

// The one way a command registers itself: its options live in a `Cli` struct (made once per
// run of slvs), `declare` adds them to the subcommand, and `run` is called with them after
// parsing:
//   const Command<SweepCli> kSweep("sweep", "description",
//                                  [](CLI::App* sub, SweepCli* cli) { sub->add_option(...); },
//                                  [](SweepCli* cli) { return run(*cli); });
template <class Cli>
struct Command {
  Command(std::string name, std::string description,
          std::function<void(CLI::App* sub, Cli* cli)> declare, std::function<int(Cli* cli)> run) {
    command_entries().push_back(
        {name, [name, description, declare, run](CLI::App& app) {
           auto cli = std::make_shared<Cli>();
           CLI::App* sub = app.add_subcommand(name, description);
           declare(sub, cli.get());
           return RegisteredCommand{sub, [cli, run] { return run(cli.get()); }};
         }});
  }
};

// An option given any number of times, every value kept in order (no default shown: none is
// given).
inline CLI::Option* add_repeated_option(CLI::App& command, const std::string& name,
                                        std::vector<std::string>& values, const std::string& help,
                                        const std::string& type_name) {
  return command.add_option(name, values, help)
      ->type_name(type_name)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->default_str("");
}

// --set KEY=VALUE, shared by every command that reads a scenario.
inline void add_set_option(CLI::App& command, std::vector<std::string>& overrides) {
  add_repeated_option(command, "--set", overrides,
                      "Override scenario keys, TOML value syntax; repeatable, applied in order "
                      "(later wins), e.g. --set task.desired_depth=0.5 --set "
                      "'simulation.mode=\"discrete\"'",
                      "KEY=VALUE");
}

}  // namespace slvs::cli
