#include "simulation_study.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>

#include <slvs/io/output_files.hpp>
#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/servo/servo_system.hpp>
#include <slvs/servo/trajectory_io.hpp>

#include "command_options.hpp"
#include "commands.hpp"
#include "json_output.hpp"
#include "plot.hpp"

namespace slvs::cli {
using json = nlohmann::ordered_json;

namespace {

std::string fmt(const char* format, double value) {
  if (!std::isfinite(value)) return std::isnan(value) ? "n/a" : (value > 0 ? "inf" : "-inf");
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

void print_summary(std::ostream& os, const ServoSystem& sys, const SimulationResult& result,
                   PlantKind plant, const std::string& outputs) {
  const SimulationSummary& s = result.summary;
  os << "scenario '" << sys.scenario.name << "': " << slvs::to_string(sys.scenario.task.features)
     << " features, " << to_string(plant) << " plant, "
     << slvs::to_string(sys.scenario.simulation.mode) << " mode\n";
  os << "  converged:   " << (s.converged ? "yes" : "no") << "\n";
  os << "  reason:      " << to_string(s.reason) << (s.detail.empty() ? "" : " (" + s.detail + ")")
     << "\n";
  os << "  time:        " << fmt("%.6g", s.t_final) << " s\n";
  os << "  final |e|:   " << fmt("%.3e", s.final_error_norm) << "\n";
  os << "  final tilt:  " << fmt("%.6g", s.final_tilt_deg) << " deg\n";
  os << "  final depth: " << fmt("%.6g", s.final_depth) << " m\n";
  os << "  steps:       " << s.steps << " (" << result.samples.size() << " samples)\n";
  os << "  outputs:     " << outputs << "\n";
  os.flush();
}

}  // namespace

std::string plot_title(const json& summary) {
  auto text = [&](const char* key) {
    const auto it = summary.find(key);
    return it != summary.end() && it->is_string() ? it->get<std::string>() : std::string("?");
  };
  return text("scenario") + ": " + text("feature_set") + ", " + text("plant") + " plant, " +
         text("mode") + " - " + text("reason");
}

int run_simulation_study(const Scenario& scenario, const std::string& out, PlantKind plant,
                         bool plot, const char* command) {
  const ServoSystem sys = build_servo_system(scenario);
  CommandOutputs::probe(out, command);  // refuses a bad --out before simulating
  SimulationOptions options;
  options.plant = plant;
  const SimulationResult result = simulate(sys, options);
  const json summary = summary_json(sys, result, plant);

  CommandOutputs outputs(out, command);
  outputs.write("trajectory.csv", trajectory_csv(sys, result));
  outputs.write("summary.json", summary.dump(2) + "\n");
  outputs.write("scenario.toml", scenario_to_toml(sys.scenario));
  if (plot) {
    plot_trajectory(outputs.file("trajectory.csv"), outputs.file("plot.png"), plot_title(summary));
    outputs.add("plot.png");
  }
  outputs.commit();
  print_summary(std::cout, sys, result, plant, outputs.listing());
  return 0;
}

std::string output_name(const std::string& scenario_name) {
  std::string name;
  for (const char c : scenario_name) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '_' || c == '-';
    name += keep ? c : '_';
  }
  if (name.empty() || name == "." || name == "..") name = "scenario";
  return name;
}

}  // namespace slvs::cli
