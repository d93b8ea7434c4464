#include "commands.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <slvs/sim/output_files.hpp>
#include <slvs/sim/scenario_toml.hpp>
#include <slvs/sim/servo_system.hpp>
#include <slvs/sim/simulate.hpp>
#include <slvs/sim/trajectory_io.hpp>

#include "json_output.hpp"
#include "plot.hpp"

namespace slvs::cli {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

std::string fmt(const char* format, double value) {
  if (!std::isfinite(value)) return std::isnan(value) ? "n/a" : (value > 0 ? "inf" : "-inf");
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

// Title of plot.png, from summary.json.
std::string plot_title(const json& summary) {
  auto text = [&](const char* key) {
    const auto it = summary.find(key);
    return it != summary.end() && it->is_string() ? it->get<std::string>() : std::string("?");
  };
  return text("scenario") + ": " + text("feature_set") + ", " + text("plant") + " plant, " +
         text("mode") + " - " + text("reason");
}

void print_summary(std::ostream& os, const ServoSystem& sys, const SimulationResult& result,
                   PlantKind plant, const std::string& out, const std::vector<std::string>& files) {
  const SimulationSummary& s = result.summary;
  os << "scenario '" << sys.scenario.name << "': " << slvs::to_string(sys.scenario.task.features)
     << " features, " << to_string(plant) << " plant, "
     << slvs::to_string(sys.scenario.simulation.mode) << " mode\n";
  os << "  converged:   " << (s.converged ? "yes" : "no") << "\n";
  os << "  reason:      " << s.reason << (s.detail.empty() ? "" : " (" + s.detail + ")") << "\n";
  os << "  time:        " << fmt("%.6g", s.t_final) << " s\n";
  os << "  final |e|:   " << fmt("%.3e", s.final_error_norm) << "\n";
  os << "  final tilt:  " << fmt("%.6g", s.final_tilt_deg) << " deg\n";
  os << "  final depth: " << fmt("%.6g", s.final_depth) << " m\n";
  os << "  steps:       " << s.steps << " (" << result.samples.size() << " samples)\n";
  os << "  outputs:     " << out << "/ (";
  for (std::size_t i = 0; i < files.size(); ++i) os << (i ? ", " : "") << files[i];
  os << ")\n";
  os.flush();
}

// Simulates and writes every output into a staged directory, committed at the very end.
int run_study(const Scenario& scenario, const std::string& out, PlantKind plant, bool plot,
              const char* command) {
  const ServoSystem sys = build_servo_system(scenario);
  { StagedDirectory probe(out, command); }  // refuses a bad --out before simulating
  SimulationOptions options;
  options.plant = plant;
  const SimulationResult result = simulate(sys, options);
  const json summary = summary_json(sys, result, plant);

  std::vector<std::string> files{"trajectory.csv", "summary.json", "scenario.toml"};
  StagedDirectory staged(out, command);
  write_file_atomic(staged.file("trajectory.csv"), trajectory_csv(sys, result));
  write_file_atomic(staged.file("summary.json"), summary.dump(2) + "\n");
  write_file_atomic(staged.file("scenario.toml"), scenario_to_toml(sys.scenario));
  if (plot) {
    plot_trajectory(staged.file("trajectory.csv"), staged.file("plot.png"), plot_title(summary));
    files.push_back("plot.png");
  }
  staged.commit();

  std::string shown = out;
  while (shown.size() > 1 && shown.back() == '/') shown.pop_back();
  print_summary(std::cout, sys, result, plant, shown, files);
  return 0;
}

}  // namespace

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

int run_demo(const RunOptions& options) {
  const Scenario scenario =
      parse_scenario(default_scenario_toml(), options.overrides, "default scenario");
  return run_study(scenario, options.out.value_or("results/demo"), PlantKind::kFullPose, true,
                   "demo");
}

int run_simulate(const std::string& scenario_file, const RunOptions& options) {
  const Scenario scenario = load_scenario_file(scenario_file, options.overrides);
  const std::string out = options.out.value_or("results/" + output_name(scenario.name));
  return run_study(scenario, out, options.planar ? PlantKind::kPlanar : PlantKind::kFullPose,
                   options.plot, "simulate");
}

int run_features(const std::string& scenario_file, const std::vector<std::string>& overrides) {
  const Scenario scenario = load_scenario_file(scenario_file, overrides);
  const ServoSystem sys = build_servo_system(scenario);
  const Pose<double> start = pose_from_position_rotation_deg<double>(
      scenario.task.initial_position, scenario.task.initial_rotation_deg);
  const Evaluation ev = evaluate_pose(sys, start);
  std::cout << features_json(sys, start, ev).dump(2) << std::endl;
  return 0;
}

int run_plot(const std::string& directory, bool print_script) {
  if (print_script) {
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

}  // namespace slvs::cli
