// What every slvs command shares: the default output directory name. Each command is one
// cmd_<name>.cpp file registering itself (command_registry.hpp); errors are thrown (ScenarioError,
// ServoError, OutputError, CliError...) and main() reports them.
#pragma once

#include <string>

namespace slvs::cli {

// The default output directory name for a scenario name: characters other than letters, digits,
// '.', '_' and '-' become '_'; "" / "." / ".." become "scenario".
std::string output_name(const std::string& scenario_name);

}  // namespace slvs::cli
