// slvs scan: a coded structured-light scan of a scenario, rendered with its ground truth
// (docs/coded_light.md, docs/cli.md).
//
//   slvs scan --scenario FILE [--pattern NAME] [--out DIR] [--set KEY=VALUE ...]
//
// DIR (default results/<scenario name>-scan-<pattern>) receives, atomically: patterns/NNN.png
// (the projector images), frames/NNN.png (the captured camera frames, in projection order),
// correspondences.csv, points.ply, decoded.png, error.png, summary.json and scenario.toml.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <slvs/coded/scan.hpp>
#include <slvs/vision/render.hpp>

#include "command_options.hpp"
#include "command_registry.hpp"
#include "commands.hpp"
#include "scan_output.hpp"

namespace slvs::cli {
namespace {

struct ScanCliOptions {
  ScenarioInput input;
  OutputOption out;
  PatternKind pattern = PatternKind::kGray;
  CLI::Option* pattern_option = nullptr;
};

std::string numbered_png(const std::string& folder, std::size_t i) {
  char name[64];
  std::snprintf(name, sizeof name, "%s/%03zu.png", folder.c_str(), i);
  return name;
}

int run_scan_command(const ScanCliOptions& o) {
  Scenario scenario = o.input.load();
  if (o.pattern_option->count() > 0) scenario.scan.pattern = o.pattern;
  const ScanSystem system = build_scan_system(scenario);
  const std::string out = o.out.or_default("results/" + output_name(scenario.name) + "-scan-" +
                                           to_string(scenario.scan.pattern));
  CommandOutputs::probe(out, "scan");
  const ScanResult result = run_scan(system);

  CommandOutputs outputs(out, "scan");
  std::filesystem::create_directory(outputs.file("patterns"));
  std::filesystem::create_directory(outputs.file("frames"));
  for (std::size_t i = 0; i < result.patterns.size(); ++i)
    outputs.write(numbered_png("patterns", i), encode_png(result.patterns[i], "scan"));
  for (std::size_t i = 0; i < result.frames.size(); ++i)
    outputs.write(numbered_png("frames", i), encode_png(result.frames[i], "scan"));
  write_scan_results(outputs, system, result);
  outputs.commit();
  std::cout << scan_summary_line(result) << "\n  outputs: " << out << "/ (patterns/, frames/, "
            << "correspondences.csv, points.ply, decoded.png, error.png, summary.json, "
               "scenario.toml)"
            << std::endl;
  return 0;
}

const Command<ScanCliOptions> kScan(
    "scan",
    "Scan the scenario's surface with a coded structured-light pattern: render the projected "
    "frames, decode, triangulate, judge against the ground truth",
    [](CLI::App* sub, ScanCliOptions* o) {
      add_scenario_input(*sub, o->input);
      o->pattern_option =
          add_enum_option(*sub, "--pattern", o->pattern, "Pattern (default: scan.pattern)");
      add_out_option(*sub, o->out, "results/<scenario name>-scan-<pattern>");
    },
    [](ScanCliOptions* o) { return run_scan_command(*o); });

}  // namespace
}  // namespace slvs::cli
