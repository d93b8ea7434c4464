// The command-line pieces of slvs sweep and slvs basin (point_command.hpp).
#include "point_command.hpp"

#include "json_output.hpp"

namespace slvs::cli {

using json = nlohmann::ordered_json;

void add_point_run_options(CLI::App& command, PointRunOptions& run) {
  command
      .add_option("--threads", run.threads,
                  "OpenMP threads per process (default: OMP_NUM_THREADS or all cores)")
      ->type_name("T")
      ->check(CLI::Range(1, 4096));
  command.add_flag("--resume", run.resume,
                   "Continue an interrupted run from its journal DIR.partial/ (same arguments)");
  command.add_flag_callback(
      "--quiet", [&run] { run.progress = false; }, "No progress lines on stderr");
}

namespace {
std::string value_name(const std::string& value) {
  return value.empty() ? std::string("none") : value;
}
}  // namespace

json counts_json(const std::map<std::string, std::map<std::string, std::size_t>>& counts) {
  json out = json::object();
  for (const auto& [column, values] : counts) {
    json c = json::object();
    for (const auto& [value, n] : values) c[value_name(value)] = n;
    out[column] = c;
  }
  return out;
}

std::string counts_line(const std::map<std::string, std::map<std::string, std::size_t>>& counts,
                        const std::string& column) {
  std::string line;
  const auto it = counts.find(column);
  if (it == counts.end()) return line;
  for (const auto& [value, n] : it->second)
    line += (line.empty() ? "" : ", ") + value_name(value) + " " + std::to_string(n);
  return line;
}

json timing_json(const PointRunResult& run) {
  return {{"seconds", json_number(run.seconds)},
          {"points_per_second",
           json_number(run.seconds > 0 ? double(run.computed) / run.seconds : 0.0)},
          {"computed", run.computed},
          {"resumed", run.resumed},
          {"threads", run.threads},
          {"processes", run.processes}};
}

}  // namespace slvs::cli
