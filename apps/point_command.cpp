// The command-line pieces of slvs sweep and slvs basin (point_command.hpp).
#include "point_command.hpp"

#include <slvs/scenario/scenario_toml.hpp>

#include "command_registry.hpp"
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

void add_point_study_options(CLI::App& command, PointStudyCli& cli, PointRunOptions& run,
                             const std::string& command_name, const std::string& param_help) {
  add_scenario_input(command, cli.input);
  add_repeated_option(command, "--param", cli.params, param_help, "KEY=LO:HI:N");
  add_out_option(command, cli.out, "results/<scenario name>-" + command_name);
  add_point_run_options(command, run);
  add_no_plot_flag(command, cli.no_plot, command_name + ".png");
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

std::string write_point_study(const std::string& command, const std::string& dir,
                              const ScenarioInput& input, const Scenario& base,
                              const PointStudyTable& table, const json& specific,
                              std::string_view plot_script, const PointRunOptions& run) {
  const std::string csv = command + ".csv", png = command + ".png";
  std::vector<std::string> files{csv, "summary.json", "scenario.toml"};
  if (!plot_script.empty()) files.push_back(png);
  json summary = {{"command", command},
                  {"scenario", base.name},
                  {"scenario_file", input.file},
                  {"overrides", input.overrides}};
  for (const auto& [key, value] : specific.items()) summary[key] = value;
  summary["points"] = table.points;
  summary["columns"] = table.columns;
  summary["counts"] = counts_json(table.counts);
  summary["timing"] = timing_json(table.run);
  summary["files"] = files;

  CommandOutputs outputs(dir, command);
  outputs.write(csv, table.csv);
  outputs.write("summary.json", summary.dump(2) + "\n");
  outputs.write("scenario.toml", scenario_to_toml(base));
  if (!plot_script.empty()) outputs.plot(plot_script, {csv, "summary.json"}, png);
  outputs.commit();
  remove_journal(run.journal_dir);
  return outputs.listing();
}

}  // namespace slvs::cli
