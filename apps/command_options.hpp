// The command-line pieces that several slvs commands share, so that each option is declared once
// and bound straight into the field it sets (a library option struct where there is one):
// - the scenario input (--scenario FILE and --set KEY=VALUE ...),
// - the output directory (--out DIR with its default), --no-plot and --quiet,
// - the image options of render and validate (into RenderOptions and DetectorOptions),
// - the epilogue of a command that writes a directory: CommandOutputs stages the files, runs the
//   plot script, commits the directory at once and prints the "outputs:" line.
// Values are checked by the library that uses them (scenario validation, StagedDirectory,
// render()); CLI11 checks only that a value parses.
#pragma once

#include <CLI/CLI.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <slvs/io/output_files.hpp>
#include <slvs/model/enum_names.hpp>
#include <slvs/scenario/scenario.hpp>
#include <slvs/vision/detect.hpp>
#include <slvs/vision/render.hpp>

namespace slvs::cli {

// --scenario FILE (required) and --set KEY=VALUE (repeatable, applied in order).
struct ScenarioInput {
  std::string file;
  std::vector<std::string> overrides;
  // The file, read and validated with the overrides applied (throws ScenarioError).
  Scenario load() const;
};
void add_scenario_input(CLI::App& command, ScenarioInput& input,
                        const std::string& help = "Scenario file (TOML)");

// --out PATH: the path given, or a default known once the scenario is read.
struct OutputOption {
  std::string path;
  CLI::Option* option = nullptr;
  std::string or_default(const std::string& fallback) const;
};
// `shown_default` is the default as --help shows it, e.g. "results/<scenario name>-sweep".
void add_out_option(CLI::App& command, OutputOption& out, const std::string& shown_default);

void add_quiet_flag(CLI::App& command, bool& quiet);

// --NAME VALUE for an enum with a name table (model/enum_names.hpp), bound straight into
// `target`: VALUE one of its names, anything else refused while parsing ("NAME: expected one of
// a, b, got 'x'"). --help shows the names and target's value as the default.
template <NamedEnum Enum>
CLI::Option* add_enum_option(CLI::App& command, const std::string& name, Enum& target,
                             const std::string& help) {
  std::string names = enum_names<Enum>();
  std::string type_name = names;
  for (std::size_t at = 0; (at = type_name.find(", ", at)) != std::string::npos;)
    type_name.replace(at, 2, "|");
  return command
      .add_option_function<std::string>(
          name,
          [name, names, &target](const std::string& text) {
            const std::optional<Enum> value = enum_from_string<Enum>(text);
            if (!value)
              throw CLI::ValidationError(name, "expected one of " + names + ", got '" + text + "'");
            target = *value;
          },
          help)
      ->type_name(type_name)
      ->default_str(to_string(target));
}
// --no-plot: `what` names what is then not written, e.g. "sweep.png".
void add_no_plot_flag(CLI::App& command, bool& no_plot, const std::string& what);

// --seed, --noise, --beam-radius, --supersampling into `render`; --gate into `detector`.
void add_image_options(CLI::App& command, RenderOptions& render, DetectorOptions& detector);

// "DIR/ (a, b, c)": the directory without trailing '/' and the files it holds.
std::string outputs_listing(const std::string& dir, const std::vector<std::string>& files);

// The output directory of a command, staged (io/output_files.hpp: written in a temporary
// sibling, replacing DIR at commit(), all or nothing). files() lists what was written, in order.
class CommandOutputs {
 public:
  CommandOutputs(std::string dir, const std::string& command);
  // Refuses a bad DIR before any computation (on every MPI rank; nothing is left behind).
  static void probe(const std::string& dir, const std::string& command);

  std::filesystem::path file(std::string_view name) const { return staged_.file(name); }
  const std::filesystem::path& staging() const { return staged_.path(); }
  void write(const std::string& name, const std::string& text);
  // Runs an embedded plot script on staged files: <script> <inputs...> <png> <extra...>.
  void plot(std::string_view script, const std::vector<std::string>& inputs, const std::string& png,
            const std::vector<std::string>& extra = {});
  // Lists a file written by other means (file(name)).
  void add(const std::string& name) { files_.push_back(name); }
  void commit() { staged_.commit(); }

  const std::vector<std::string>& files() const { return files_; }
  std::string listing() const { return outputs_listing(dir_, files_); }

 private:
  std::string dir_;
  StagedDirectory staged_;
  std::vector<std::string> files_;
};

}  // namespace slvs::cli
