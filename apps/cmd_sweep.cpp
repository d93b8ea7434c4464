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

#include "command_registry.hpp"
#include "commands.hpp"
#include "json_output.hpp"
#include "plot.hpp"
#include "point_command.hpp"

namespace slvs::cli {

std::string_view sweep_plot_script();  // apps/sweep_plot.py, embedded at build time

namespace {

using json = nlohmann::ordered_json;

struct SweepCli {
  std::string scenario;
  std::vector<std::string> params;
  std::vector<std::string> overrides;
  std::string out;
  long samples = 0;
  std::uint64_t seed = 0;
  int threads = 0;
  bool resume = false;
  bool no_plot = false;
  bool quiet = false;
  CLI::Option* samples_option = nullptr;
  CLI::Option* seed_option = nullptr;
  CLI::Option* out_option = nullptr;
};

std::string counts_line(const std::map<std::string, std::size_t>& counts) {
  std::string line;
  for (const auto& [value, n] : counts)
    line += (line.empty() ? "" : ", ") + (value.empty() ? std::string("none") : value) + " " +
            std::to_string(n);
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

int run(const SweepCli& cli) {
  const Scenario base = load_scenario_file(cli.scenario, cli.overrides);
  if (cli.seed_option->count() > 0 && cli.samples_option->count() == 0)
    throw AnalysisError("--seed: only with --samples (Monte Carlo)");
  SweepOptions options;
  const bool monte_carlo = cli.samples_option->count() > 0;
  if (monte_carlo) {
    if (cli.samples < 1)
      throw AnalysisError("--samples: must be >= 1, got " + std::to_string(cli.samples));
    options.samples = std::size_t(cli.samples);
    options.seed = cli.seed;
  }
  for (const std::string& text : cli.params)
    options.params.push_back(parse_param_range(text, "--param", !monte_carlo));
  check_sweep_options(base, options);

  const std::string out =
      cli.out_option->count() > 0 ? cli.out : "results/" + output_name(base.name) + "-sweep";
  // Refuse a bad --out before any computation (StagedDirectory checks it; nothing is left), on
  // every rank.
  run_on_root([&] { StagedDirectory probe(out, "sweep"); });
  options.run.threads = cli.threads;
  options.run.journal_dir = journal_directory_for(out);
  options.run.resume = cli.resume;
  options.run.progress = !cli.quiet;
  options.run.label = "sweep";

  const SweepResult result = run_sweep(base, options);
  if (!result.run.root) return 0;

  std::vector<std::string> files{"sweep.csv", "summary.json", "scenario.toml"};
  if (!cli.no_plot) files.push_back("sweep.png");
  json params = json::array();
  for (const ParamRange& r : options.params)
    params.push_back({{"key", r.key},
                      {"lo", json_number(r.lo)},
                      {"hi", json_number(r.hi)},
                      {"count", monte_carlo ? json(nullptr) : json(r.count)}});
  json counts = json::object();
  for (const auto& [column, values] : result.counts) {
    json c = json::object();
    for (const auto& [value, n] : values) c[value.empty() ? std::string("none") : value] = n;
    counts[column] = c;
  }
  const json summary = {{"command", "sweep"},
                        {"scenario", base.name},
                        {"scenario_file", cli.scenario},
                        {"overrides", cli.overrides},
                        {"mode", monte_carlo ? "monte_carlo" : "grid"},
                        {"params", params},
                        {"samples", monte_carlo ? json(*options.samples) : json(nullptr)},
                        {"seed", monte_carlo ? json(options.seed) : json(nullptr)},
                        {"points", result.rows.size()},
                        {"columns", result.columns},
                        {"counts", counts},
                        {"timing", timing_json(result.run)},
                        {"files", files}};

  StagedDirectory staged(out, "sweep");
  write_file_atomic(staged.file("sweep.csv"), sweep_csv(result));
  write_file_atomic(staged.file("summary.json"), summary.dump(2) + "\n");
  write_file_atomic(staged.file("scenario.toml"), scenario_to_toml(base));
  if (!cli.no_plot)
    run_plot_script(plot_interpreter(), sweep_plot_script(),
                    {staged.file("sweep.csv").string(), staged.file("summary.json").string(),
                     staged.file("sweep.png").string()},
                    staged.file("sweep.png"));
  staged.commit();
  remove_journal(options.run.journal_dir);

  std::string shown = out;
  while (shown.size() > 1 && shown.back() == '/') shown.pop_back();
  std::string shape;
  if (monte_carlo) {
    shape = "Monte Carlo, seed " + std::to_string(options.seed);
  } else {
    for (const ParamRange& r : options.params)
      shape += (shape.empty() ? "grid " : " x ") + std::to_string(r.count);
  }
  const auto count_of = [&](const char* column) {
    const auto it = result.counts.find(column);
    return it == result.counts.end() ? std::string() : counts_line(it->second);
  };
  std::cout << "sweep '" << base.name << "': " << result.rows.size() << " points (" << shape
            << ")\n"
            << "  outcome:     " << count_of("outcome") << "\n"
            << "  equilibrium: " << count_of("eq_kind") << "\n"
            << "  stability:   " << count_of("stability") << "\n"
            << "  simulation:  " << count_of("sim_reason") << "\n"
            << "  outputs:     " << shown << "/ (";
  for (std::size_t i = 0; i < files.size(); ++i) std::cout << (i ? ", " : "") << files[i];
  std::cout << ")" << std::endl;
  return 0;
}

const CommandRegistration kSweep("sweep", [](CLI::App& app) {
  auto cli = std::make_shared<SweepCli>();
  CLI::App* sub = app.add_subcommand(
      "sweep",
      "Equilibrium, local stability and a simulation at every point of a grid (or Monte Carlo "
      "sample) over numeric scenario keys; writes sweep.csv, summary.json, scenario.toml, "
      "sweep.png");
  sub->add_option("--scenario", cli->scenario, "Scenario file (TOML)")
      ->type_name("FILE")
      ->required();
  sub->add_option("--param", cli->params,
                  "Swept key and range: N values from LO to HI (grid; several --param make the "
                  "Cartesian product, the last varying fastest), or KEY=LO:HI with --samples; "
                  "KEY is any numeric scenario key, e.g. controller.gain, "
                  "errors.sensor_rotation_deg[1]")
      ->type_name("KEY=LO:HI:N")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cli->samples_option =
      sub->add_option("--samples", cli->samples,
                      "Monte Carlo: this many points drawn uniformly in the --param boxes (N is "
                      "then ignored)")
          ->type_name("N");
  cli->seed_option = sub->add_option("--seed", cli->seed,
                                     "Monte Carlo seed (default 0): point i depends only on "
                                     "(seed, i)")
                         ->type_name("S");
  cli->out_option = sub->add_option("--out", cli->out, "Output directory (replaced on success)")
                        ->type_name("DIR")
                        ->default_str("results/<scenario name>-sweep");
  add_set_option(*sub, cli->overrides);
  add_point_run_options(*sub, cli->threads, cli->resume, cli->quiet);
  sub->add_flag("--no-plot", cli->no_plot, "Do not write sweep.png (no Python needed)");
  return RegisteredCommand{sub, [cli] { return run_reporting_on_root([&] { return run(*cli); }); }};
});

}  // namespace
}  // namespace slvs::cli
