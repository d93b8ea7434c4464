// The command-line pieces shared by several slvs commands (command_options.hpp).
#include "command_options.hpp"

#include <slvs/io/plot_script.hpp>
#include <slvs/parallel/process_group.hpp>
#include <slvs/scenario/scenario_toml.hpp>

#include "command_registry.hpp"
#include "plot.hpp"

namespace slvs::cli {

Scenario ScenarioInput::load() const {
  return load_scenario_file(file, overrides);
}

void add_scenario_input(CLI::App& command, ScenarioInput& input, const std::string& help) {
  command.add_option("--scenario", input.file, help)->type_name("FILE")->required();
  add_set_option(command, input.overrides);
}

std::string OutputOption::or_default(const std::string& fallback) const {
  return option != nullptr && option->count() > 0 ? path : fallback;
}

void add_out_option(CLI::App& command, OutputOption& out, const std::string& shown_default) {
  out.option = command.add_option("--out", out.path, "Output directory (replaced on success)")
                   ->type_name("DIR")
                   ->default_str(shown_default);
}

void add_quiet_flag(CLI::App& command, bool& quiet) {
  command.add_flag("--quiet", quiet, "No progress lines on stderr");
}

void add_no_plot_flag(CLI::App& command, bool& no_plot, const std::string& what) {
  command.add_flag("--no-plot", no_plot, "Do not write " + what + " (no Python needed)");
}

void add_image_options(CLI::App& command, RenderOptions& render, DetectorOptions& detector) {
  command.add_option("--seed", render.seed, "Noise seed")->capture_default_str();
  command.add_option("--noise", render.read_noise, "Read noise, grey levels (standard deviation)")
      ->capture_default_str();
  command.add_option("--beam-radius", render.beam_radius, "Laser 1/e^2 beam radius, m")
      ->capture_default_str();
  command.add_option("--supersampling", render.supersampling, "Rays per pixel along each axis")
      ->capture_default_str();
  command
      .add_option("--gate", detector.gate,
                  "Detector: maximum distance of a spot to its laser's epipolar segment, px "
                  "(widen it for a misaligned sensor)")
      ->capture_default_str();
}

std::string outputs_listing(const std::string& dir, const std::vector<std::string>& files) {
  std::string shown = dir;
  while (shown.size() > 1 && shown.back() == '/') shown.pop_back();
  shown += "/ (";
  for (std::size_t i = 0; i < files.size(); ++i) shown += (i ? ", " : "") + files[i];
  return shown + ")";
}

CommandOutputs::CommandOutputs(std::string dir, const std::string& command)
    : dir_(std::move(dir)), staged_(dir_, command) {}

void CommandOutputs::probe(const std::string& dir, const std::string& command) {
  run_on_root([&] { StagedDirectory refused_or_removed(dir, command); });
}

void CommandOutputs::write(const std::string& name, const std::string& text) {
  write_file_atomic(staged_.file(name), text);
  files_.push_back(name);
}

void CommandOutputs::plot(std::string_view script, const std::vector<std::string>& inputs,
                          const std::string& png, const std::vector<std::string>& extra) {
  std::vector<std::string> args;
  for (const std::string& name : inputs) args.push_back(staged_.file(name).string());
  args.push_back(staged_.file(png).string());
  args.insert(args.end(), extra.begin(), extra.end());
  run_plot_script(plot_interpreter(), script, args, staged_.file(png));
  files_.push_back(png);
}

}  // namespace slvs::cli
