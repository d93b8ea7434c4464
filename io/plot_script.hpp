// Running an embedded plotting script (apps/sweep_plot.py, apps/basin_plot.py) with an external
// Python interpreter, without a shell.
//
// Contract: the script text is written to a private temporary file, run as
//   <interpreter> <script file> <args...>
// with stdin from /dev/null and stdout + stderr captured, then removed. The script must run alone
// (the apps/ scripts are embedded with apps/plot_common.py inlined). The scripts follow the
// convention of apps/plot_common.py: exit 0 done, 2 bad input, 3 matplotlib cannot be imported.
// Every failure (interpreter missing, matplotlib missing, non-zero exit, no PNG written at `png`)
// throws OutputError with a one-line message starting with "plot: ".
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace slvs::inline io {

void run_plot_script(const std::string& interpreter, std::string_view script,
                     const std::vector<std::string>& args, const std::filesystem::path& png);

}  // namespace slvs::inline io
