// slvs sweep: equilibrium, stability and simulation over a grid or a Monte Carlo sample of
// numeric scenario keys (analysis/sweep.hpp; docs/analysis.md).
//
//   slvs sweep --scenario FILE --param KEY=LO:HI:N [--param ...] [--samples N --seed S]
//              [--out DIR] [--set KEY=VALUE ...] [--threads T] [--resume] [--no-plot] [--quiet]
//
// Writes DIR/sweep.csv, summary.json, scenario.toml and sweep.png (default DIR:
// results/<scenario name>-sweep), all at once at the end; completed points are journaled in
// DIR.partial/ meanwhile (--resume continues an interrupted run). Under mpirun the points are
// split across the ranks and rank 0 writes the outputs.
#include <cstdint>
#include <iostream>
#include <memory>

#include <slvs/analysis/sweep.hpp>
#include <slvs/io/output_files.hpp>
#include <slvs/io/plot_script.hpp>
#include <slvs/scenario/scenario_toml.hpp>

#include "command_options.hpp"
#include "command_registry.hpp"
#include "commands.hpp"
#include "json_output.hpp"
#include "plot.hpp"
#include "point_command.hpp"

namespace slvs::cli {

std::string_view sweep_plot_script();  // apps/sweep_plot.py, embedded at build time

namespace {

using json = nlohmann::ordered_json;

struct SweepCli : PointStudyCli {
  long samples = 0;
  SweepOptions options;  // --seed, --threads, --resume, --quiet bound here
  CLI::Option* samples_option = nullptr;
  CLI::Option* seed_option = nullptr;
};

int run(SweepCli& cli) {
  const Scenario base = cli.input.load();
  if (cli.seed_option->count() > 0 && cli.samples_option->count() == 0)
    throw AnalysisError("--seed: only with --samples (Monte Carlo)");
  SweepOptions& options = cli.options;
  const bool monte_carlo = cli.samples_option->count() > 0;
  if (monte_carlo) {
    if (cli.samples < 1)
      throw AnalysisError("--samples: must be >= 1, got " + std::to_string(cli.samples));
    options.samples = std::size_t(cli.samples);
  }
  for (const std::string& text : cli.params)
    options.params.push_back(parse_param_range(text, "--param", !monte_carlo));
  check_sweep_options(base, options);

  const std::string out = cli.out.or_default("results/" + output_name(base.name) + "-sweep");
  CommandOutputs::probe(out, "sweep");
  options.run.journal_dir = journal_directory_for(out);

  const SweepResult result = run_sweep(base, options);
  if (!result.run.root) return 0;

  json params = json::array();
  for (const ParamRange& r : options.params)
    params.push_back({{"key", r.key},
                      {"lo", json_number(r.lo)},
                      {"hi", json_number(r.hi)},
                      {"count", monte_carlo ? json(nullptr) : json(r.count)}});
  const json specific = {{"mode", monte_carlo ? "monte_carlo" : "grid"},
                         {"params", params},
                         {"samples", monte_carlo ? json(*options.samples) : json(nullptr)},
                         {"seed", monte_carlo ? json(options.seed) : json(nullptr)}};
  const std::string listing = write_point_study(
      "sweep", out, cli.input, base, study_table(result, sweep_csv(result)), specific,
      cli.no_plot ? std::string_view() : sweep_plot_script(), options.run);

  std::string shape;
  if (monte_carlo) {
    shape = "Monte Carlo, seed " + std::to_string(options.seed);
  } else {
    for (const ParamRange& r : options.params)
      shape += (shape.empty() ? "grid " : " x ") + std::to_string(r.count);
  }
  const auto count_of = [&](const char* column) { return counts_line(result.counts, column); };
  std::cout << "sweep '" << base.name << "': " << result.points.size() << " points (" << shape
            << ")\n"
            << "  outcome:     " << count_of("outcome") << "\n"
            << "  equilibrium: " << count_of("eq_kind") << "\n"
            << "  stability:   " << count_of("stability") << "\n"
            << "  simulation:  " << count_of("sim_reason") << "\n"
            << "  outputs:     " << listing << std::endl;
  return 0;
}

const Command<SweepCli> kSweep(
    "sweep",
    "Equilibrium, local stability and a simulation at every point of a grid (or Monte Carlo "
    "sample) over numeric scenario keys; writes sweep.csv, summary.json, scenario.toml, "
    "sweep.png",
    [](CLI::App* sub, SweepCli* cli) {
      add_point_study_options(
          *sub, *cli, cli->options.run, "sweep",
          "Swept key and range: N values from LO to HI (grid; several --param make the "
          "Cartesian product, the last varying fastest), or KEY=LO:HI with --samples; "
          "KEY is any numeric scenario key, e.g. controller.gain, "
          "errors.sensor_rotation_deg[1]");
      cli->samples_option =
          sub->add_option(
                 "--samples", cli->samples,
                 "Monte Carlo: this many points drawn uniformly in the --param boxes (N is "
                 "then ignored)")
              ->type_name("N");
      cli->seed_option = sub->add_option("--seed", cli->options.seed,
                                         "Monte Carlo seed (default 0): point i depends only on "
                                         "(seed, i)")
                             ->type_name("S");
    },
    [](SweepCli* cli) { return run_reporting_on_root([&] { return run(*cli); }); });

}  // namespace
}  // namespace slvs::cli
