// slvs certify / slvs check-certificate: certified regions of attraction of the planar servo
// loop under boxes of calibration error (analysis/certify_servo.hpp, docs/certify.md).
//
//   slvs certify --scenario FILE --param KEY=LO:HI [...] [--lyapunov quadratic|error]
//                [--budget SECONDS] [--level C] [--threads T] [--out DIR] [--set ...]
//                [--no-plot] [--quiet]
//   slvs check-certificate FILE [--threads T] [--first-failure] [--quiet]
//
// certify writes DIR/certificate.json, scenario.toml, basin_slices.csv and certificate.png
// (default DIR: results/<scenario name>-certify) at the end, all or nothing. Exit 0 when
// certified, 1 when refused or failed (the certificate is still written: it records why and
// the counterexamples), 2 on bad input. check-certificate exits 0 when every box passes, 1 on
// any failure.
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include <slvs/analysis/certify_check.hpp>
#include <slvs/analysis/certify_servo.hpp>
#include <slvs/analysis/plot_script.hpp>
#include <slvs/analysis/point_runner.hpp>
#include <slvs/sim/output_files.hpp>
#include <slvs/sim/scenario_toml.hpp>
#include <slvs/sim/simulate.hpp>

#include "command_registry.hpp"
#include "commands.hpp"
#include "plot.hpp"

namespace slvs::cli {

std::string_view certify_plot_script();  // apps/certify_plot.py, embedded at build time

namespace {

struct CertifyCli {
  std::string scenario;
  std::vector<std::string> params;
  std::vector<std::string> overrides;
  std::string lyapunov = "quadratic";
  double budget = 60.0;
  double level = 0.0;
  int threads = 0;
  std::string out;
  int slice_points = 15;
  bool improve = false;
  bool no_plot = false;
  bool quiet = false;
  CLI::Option* out_option = nullptr;
  CLI::Option* level_option = nullptr;
};

// Starts on two slices through x* (alpha-beta at gamma*, alpha-gamma at beta*), simulated with
// the planar plant at the centre of the parameter box.
std::string basin_slices(const ServoCertificate& cert, const Scenario& base,
                         const std::vector<ServoParameterRange>& ranges, int n, bool quiet) {
  Scenario s = base;
  for (const auto& r : ranges)
    s = with_scenario_number(s, servo_parameter_key(r.parameter), 0.5 * (r.lower + r.upper));
  const ServoSystem sys = build_servo_system(s);
  const Eigen::Vector3d xs = cert.candidate.center;
  const Box root =
      cert.result.shell.preorder.empty() ? Box(xs, xs) : cert.result.shell.root.head(3);
  std::ostringstream csv;
  csv << "slice,alpha,beta,gamma,V,class\n";
  csv.precision(10);
  SimulationOptions so;
  so.plant = PlantKind::kPlanar;
  so.record_samples = false;
  const double ha = std::max(0.3, 1.5 * (root.hi(0) - root.lo(0)) / 2);
  const double hg = std::max(0.1 * xs(2), 1.5 * (root.hi(2) - root.lo(2)) / 2);
  long done = 0;
  for (int slice = 0; slice < 2; ++slice)
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < n; ++k) {
        const double u = n > 1 ? -1.0 + 2.0 * i / (n - 1) : 0.0;
        const double w = n > 1 ? -1.0 + 2.0 * k / (n - 1) : 0.0;
        Eigen::Vector3d x = xs;
        x(0) += ha * u;
        if (slice == 0)
          x(1) += ha * w;
        else
          x(2) += hg * w;
        std::string cls;
        try {
          const SimulationResult r = simulate(sys, so, pose_for_plane(sys, x));
          cls = r.summary.converged ? "converged" : r.summary.reason;
        } catch (const std::exception&) {
          cls = "invalid";
        }
        const Eigen::Vector3d d = x - xs;
        csv << (slice == 0 ? "alpha_beta" : "alpha_gamma") << ',' << x(0) << ',' << x(1) << ','
            << x(2) << ',' << d.dot(cert.candidate.P * d) << ',' << cls << '\n';
        if (!quiet && ++done % 100 == 0)
          std::cerr << "certify: basin slices " << done << "/" << 2 * n * n << "\n";
      }
  return csv.str();
}

int run(const CertifyCli& cli) {
  const Scenario base = load_scenario_file(cli.scenario, cli.overrides);
  if (cli.params.empty()) throw AnalysisError("--param: at least one KEY=LO:HI is required");
  std::vector<ServoParameterRange> ranges;
  for (const std::string& text : cli.params) {
    const ParamRange r = parse_param_range(text, "--param", false);
    if (r.count != 0) throw AnalysisError("--param '" + text + "': expected KEY=LO:HI (no :N)");
    const auto key = servo_parameter_from_key(r.key);
    if (!key)
      throw AnalysisError("--param '" + text + "': unknown key '" + r.key +
                          "' (expected errors.fx_scale, errors.fy_scale, errors.u0_offset, "
                          "errors.v0_offset or controller.gain)");
    ranges.push_back({*key, r.lo, r.hi});
  }
  if (cli.lyapunov != "quadratic" && cli.lyapunov != "error")
    throw AnalysisError("--lyapunov: expected quadratic or error, got '" + cli.lyapunov + "'");
  if (!(cli.budget > 0.0) || !std::isfinite(cli.budget))
    throw AnalysisError("--budget: must be a positive number of seconds");
  if (cli.level_option->count() > 0 && !(cli.level > 0.0))
    throw AnalysisError("--level: must be > 0");
  const std::string out =
      cli.out_option->count() > 0 ? cli.out : "results/" + output_name(base.name) + "-certify";
  { StagedDirectory probe(out); }  // refuses a bad --out; leaves nothing

  ServoCertifyOptions options;
  options.kind = cli.lyapunov == "error" ? CandidateKind::kError : CandidateKind::kQuadratic;
  options.improve = cli.improve;
  options.certify.budget_seconds = cli.budget;
  if (cli.threads < 0) throw AnalysisError("--threads: must be >= 0 (0: all cores)");
  options.certify.threads = cli.threads;
  if (!cli.quiet)
    options.certify.progress = [](const std::string& line) {
      std::cerr << "certify: " << line << "\n";
    };
  if (cli.level_option->count() > 0) options.certify.level = cli.level;
  if (!cli.quiet)
    std::cerr << "certify: falsification, then branch and bound (budget " << cli.budget << " s)\n";
  const ServoCertificate cert = certify_servo(base, ranges, options);
  const CertifyResult& r = cert.result;

  const std::string certificate = certificate_json(cert);
  std::vector<std::string> files{"certificate.json", "scenario.toml"};
  StagedDirectory staged(out);
  write_file_atomic(staged.file("certificate.json"), certificate);
  write_file_atomic(staged.file("scenario.toml"), scenario_to_toml(base));
  if (!cli.no_plot) {
    write_file_atomic(staged.file("basin_slices.csv"),
                      basin_slices(cert, base, ranges, cli.slice_points, cli.quiet));
    run_plot_script(
        plot_interpreter(), certify_plot_script(),
        {staged.file("certificate.json").string(), staged.file("basin_slices.csv").string(),
         staged.file("certificate.png").string()},
        staged.file("certificate.png"));
    files.push_back("basin_slices.csv");
    files.push_back("certificate.png");
  }
  staged.commit();

  std::cout << "certify '" << base.name << "': " << r.verdict;
  if (!r.detail.empty()) std::cout << " (" << r.detail << ")";
  std::cout << "\n  candidate:   " << to_string(cert.candidate.kind) << " (" << cert.P_method
            << ")\n  level c:     " << r.level << "  (eps " << r.eps << ", started at "
            << r.initial_level << ")\n  boxes:       " << r.stats.shell_boxes << " evaluated, "
            << r.stats.leaves << " leaves (" << r.stats.outside << " outside, " << r.stats.inner
            << " inner, " << r.stats.decrease << " decrease), " << r.stats.local << " local, "
            << r.stats.parameter_cells << " parameter cells\n  time:        " << cert.seconds
            << " s\n";
  if (r.counterexamples.empty()) {
    std::cout << "  counterexamples: none found\n";
  } else {
    for (const Counterexample& c : r.counterexamples) {
      std::cout << "  counterexample (" << c.kind << "): V = " << c.V << ", dV/dt = " << c.Vdot
                << ", margin = " << c.margin << " at z = (";
      for (int i = 0; i < c.z.size(); ++i) std::cout << (i ? ", " : "") << c.z(i);
      std::cout << ")\n";
    }
  }
  std::string shown = out;
  while (shown.size() > 1 && shown.back() == '/') shown.pop_back();
  std::cout << "  outputs:     " << shown << "/ (";
  for (std::size_t i = 0; i < files.size(); ++i) std::cout << (i ? ", " : "") << files[i];
  std::cout << ")" << std::endl;
  return r.verdict == "certified" ? 0 : 1;
}

struct CheckCli {
  std::string file;
  int threads = 0;
  bool first_failure = false;
  bool quiet = false;
};

int run_check(const CheckCli& cli) {
  const std::string text = read_text_file(cli.file);
  CheckOptions o;
  o.threads = cli.threads;
  o.progress = !cli.quiet;
  o.stop_at_first_failure = cli.first_failure;
  const CheckResult r = check_certificate(text, o);
  std::cout << "check-certificate '" << cli.file << "': " << (r.ok ? "passed" : "FAILED") << " ("
            << r.shell_leaves << " shell leaves, " << r.local_leaves << " local leaves, "
            << r.evaluations << " boxes evaluated, " << r.seconds << " s)\n";
  for (const std::string& f : r.failures) std::cout << "  failure: " << f << "\n";
  if (r.failed > long(r.failures.size()))
    std::cout << "  ... " << r.failed - long(r.failures.size()) << " more failures\n";
  return r.ok ? 0 : 1;
}

const CommandRegistration kCertify("certify", [](CLI::App& app) {
  auto cli = std::make_shared<CertifyCli>();
  CLI::App* sub = app.add_subcommand(
      "certify",
      "Prove a region of attraction {V <= c} of the planar loop for every parameter in a box "
      "(interval branch and bound); writes certificate.json, scenario.toml, basin_slices.csv, "
      "certificate.png");
  sub->add_option("--scenario", cli->scenario, "Scenario file (TOML)")
      ->type_name("FILE")
      ->required();
  sub->add_option("--param", cli->params,
                  "Parameter box: errors.fx_scale, errors.fy_scale, errors.u0_offset, "
                  "errors.v0_offset, controller.gain")
      ->type_name("KEY=LO:HI")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sub->add_option("--lyapunov", cli->lyapunov,
                  "Candidate: quadratic (Lyapunov equation) or error (|e|^2)")
      ->type_name("quadratic|error");
  sub->add_option("--budget", cli->budget, "Time budget in seconds (default 60)")
      ->type_name("SECONDS");
  cli->level_option =
      sub->add_option("--level", cli->level,
                      "Certify this level c (refused if anything fails) instead of the largest")
          ->type_name("C");
  sub->add_option("--threads", cli->threads,
                  "Threads of the branch and bound (default 0: all cores; the result does not "
                  "depend on it)")
      ->type_name("T");
  sub->add_flag("--improve", cli->improve, "Improve the quadratic P by NLopt first");
  sub->add_option("--slice-points", cli->slice_points, "Basin slice grid size (default 15)")
      ->type_name("N")
      ->check(CLI::Range(2, 200));
  cli->out_option = sub->add_option("--out", cli->out, "Output directory (replaced on success)")
                        ->type_name("DIR")
                        ->default_str("results/<scenario name>-certify");
  add_set_option(*sub, cli->overrides);
  sub->add_flag("--no-plot", cli->no_plot, "No basin slices and no certificate.png");
  sub->add_flag("--quiet", cli->quiet, "No progress lines on stderr");
  return RegisteredCommand{sub, [cli] { return run(*cli); }};
});

const CommandRegistration kCheck("check-certificate", [](CLI::App& app) {
  auto cli = std::make_shared<CheckCli>();
  CLI::App* sub = app.add_subcommand(
      "check-certificate",
      "Re-verify every box of a certificate.json independently (MPFI); exit 1 on any failure");
  sub->add_option("file", cli->file, "certificate.json")->type_name("FILE")->required();
  sub->add_option("--threads", cli->threads, "OpenMP threads (default: all cores)")
      ->type_name("T")
      ->check(CLI::Range(1, 4096));
  sub->add_flag("--first-failure", cli->first_failure, "Stop at the first failure");
  sub->add_flag("--quiet", cli->quiet, "No progress lines on stderr");
  return RegisteredCommand{sub, [cli] { return run_check(*cli); }};
});

}  // namespace
}  // namespace slvs::cli
