// slvs certify / slvs check-certificate: certified regions of attraction of the planar servo
// loop under boxes of calibration error (verify/certify_servo.hpp, docs/certify.md).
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
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include <slvs/checker/check_certificate.hpp>
#include <slvs/io/output_files.hpp>
#include <slvs/io/plot_script.hpp>
#include <slvs/parallel/point_runner.hpp>
#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/servo/simulate.hpp>
#include <slvs/verify/certify_cells.hpp>
#include <slvs/verify/certify_json.hpp>
#include <slvs/verify/certify_polynomial.hpp>
#include <slvs/verify/certify_servo.hpp>

#include "command_options.hpp"
#include "command_registry.hpp"
#include "commands.hpp"
#include "plot.hpp"

namespace slvs::cli {

std::string_view certify_plot_script();  // apps/certify_plot.py, embedded at build time

namespace {

struct CertifyCli {
  ScenarioInput input;
  std::vector<std::string> params;
  OutputOption out;
  int slice_points = 15;
  bool no_plot = false;
  bool quiet = false;
  int cells = 0;  // --cells N: cell-wise (certify_cells.hpp); 0: one certificate for the box
  double cell_fraction = 0.9;
  int cell_depth = 12;
  int cell_grid = 0;
  // --lyapunov, --p-choice, --improve, --budget, --max-boxes, --level, --threads bound here
  // (checked by check_certify_options); threads default to 0, all cores.
  ServoCertifyOptions options = [] {
    ServoCertifyOptions o;
    o.certify.threads = 0;
    return o;
  }();
};

// --budget SECONDS and --max-boxes N (exclusive), bound into `o`: the budget options of certify
// and certify-field.
void add_budget_options(CLI::App& command, CertifyOptions& o) {
  CLI::Option* budget =
      command.add_option("--budget", o.budget_seconds, "Time budget in seconds (default 60)")
          ->type_name("SECONDS");
  command
      .add_option("--max-boxes", o.work_budget,
                  "Work budget: boxes evaluated in all (instead of --budget); the certificate "
                  "then depends only on the inputs")
      ->type_name("N")
      ->check(CLI::Range(1L, 1000000000000L))
      ->excludes(budget);
}

std::string budget_text(const CertifyOptions& o) {
  return o.work_budget > 0 ? std::to_string(o.work_budget) + " boxes"
                           : std::to_string(o.budget_seconds) + " s";
}

std::string run_json(const CertifyResult& r, double seconds) {
  return certificate_parts::run_record(r, seconds).dump(1) + "\n";
}

// A certified set: {(x - center)' P (x - center) <= level} (empty when level is 0).
struct CertifiedSet {
  Eigen::Matrix3d P;
  Eigen::Vector3d center;
  double level = 0.0;
  bool contains(const Eigen::Vector3d& x) const {
    const Eigen::Vector3d d = x - center;
    return level > 0.0 && d.dot(P * d) <= level;
  }
};

CertifiedSet certified_set(const ServoCertificate& cert) {
  return {cert.candidate.P, cert.candidate.center,
          cert.result.verdict == CertifyVerdict::kCertified ? cert.result.level : 0.0};
}

struct BasinSlices {
  std::string csv;
  long converged = 0;         // sampled starts that converged
  long covered = 0;           // of which inside the main set
  long covered_by_every = 0;  // of which inside every set given (cells: an unknown p)
};

// Starts on two slices through x* (alpha-beta at gamma*, alpha-gamma at beta*), simulated with
// the planar plant at the centre of the parameter box, with V of the main set (the certificate's,
// or the cell holding the box's centre) and whether each converged start is covered.
BasinSlices basin_slices(const CertifiedSet& main_set, const std::vector<CertifiedSet>& every,
                         const Box& root, const Scenario& base,
                         const std::vector<ServoParameterRange>& ranges, int n, bool quiet) {
  Scenario s = base;
  for (const auto& r : ranges)
    s = ScenarioKey(servo_parameter_key(r.parameter)).with(s, 0.5 * (r.lower + r.upper));
  const ServoSystem sys = build_servo_system(s);
  const Eigen::Vector3d xs = main_set.center;
  BasinSlices out;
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
          cls = r.summary.converged ? "converged" : to_string(r.summary.reason);
        } catch (const std::exception&) {
          cls = "invalid";
        }
        if (cls == "converged") {
          ++out.converged;
          out.covered += main_set.contains(x);
          out.covered_by_every +=
              !every.empty() && std::all_of(every.begin(), every.end(),
                                            [&](const CertifiedSet& c) { return c.contains(x); });
        }
        const Eigen::Vector3d d = x - xs;
        csv << (slice == 0 ? "alpha_beta" : "alpha_gamma") << ',' << x(0) << ',' << x(1) << ','
            << x(2) << ',' << d.dot(main_set.P * d) << ',' << cls << '\n';
        if (!quiet && ++done % 100 == 0)
          std::cerr << "certify: basin slices " << done << "/" << 2 * n * n << "\n";
      }
  out.csv = csv.str();
  return out;
}

// The sampled slices of a certified set, written with their plot; the coverage line of stdout.
// The slices are sized by the certificate's shell root (x* alone when it has none).
BasinSlices write_basin_slices(CommandOutputs& outputs, const ServoCertificate& main,
                               const std::vector<CertifiedSet>& every, const Scenario& base,
                               const std::vector<ServoParameterRange>& ranges, int n, bool quiet) {
  const Box root = main.result.shell.preorder.empty()
                       ? Box(main.candidate.center, main.candidate.center)
                       : main.result.shell.root.head(3);
  BasinSlices slices = basin_slices(certified_set(main), every, root, base, ranges, n, quiet);
  outputs.write("basin_slices.csv", slices.csv);
  outputs.plot(certify_plot_script(), {"certificate.json", "basin_slices.csv"}, "certificate.png");
  return slices;
}

std::string coverage_text(const BasinSlices& b, bool cells) {
  auto pct = [&](long k) {
    return b.converged ? std::to_string(100.0 * double(k) / double(b.converged)) + " %"
                       : std::string("-");
  };
  return std::to_string(b.converged) + " sampled starts converged; " + pct(b.covered) +
         (cells ? " inside the centre cell's set, " + pct(b.covered_by_every) +
                      " inside every cell's (an unknown p)"
                : " inside the certified set");
}

// --cells N: the parameter box cut into cells, each certified with its own P (certify_cells.hpp).
int run_cells(const CertifyCli& cli, const Scenario& base,
              const std::vector<ServoParameterRange>& ranges, const std::string& out) {
  CellCertifyOptions o;
  o.servo = cli.options;
  o.fraction = cli.cell_fraction;
  o.max_cells = cli.cells;
  o.max_depth = cli.cell_depth;
  o.initial_depth = cli.cell_grid * int(ranges.size());
  if (!cli.quiet) {
    o.progress = [](const std::string& line) { std::cerr << "certify: " << line << "\n"; };
    std::cerr << "certify: up to " << cli.cells << " cells, each at " << cli.cell_fraction
              << " of its falsification bound (budget " << budget_text(o.servo.certify)
              << " per cell)\n";
  }
  const CellsCertificate cert = certify_servo_cells(base, ranges, o);

  CommandOutputs outputs(out, "certify");
  outputs.write("certificate.json", cells_certificate_json(cert));
  certificate_parts::json run;
  run["seconds"] = cert.seconds;
  run["cells_tried"] = cert.cells_tried;
  run["work"] = cert.work;
  run["threads"] = o.servo.certify.threads;
  outputs.write("scenario.toml", scenario_to_toml(base));
  std::string coverage;
  const bool certified = cert.verdict == CertifyVerdict::kCertified && !cert.cells.empty();
  if (!cli.no_plot && certified) {
    std::vector<CertifiedSet> every;
    for (const ServoCertificate& c : cert.cells) every.push_back(certified_set(c));
    const BasinSlices slices = write_basin_slices(outputs, cert.cells[centre_cell(cert)], every,
                                                  base, ranges, cli.slice_points, cli.quiet);
    coverage = coverage_text(slices, true);
    run["basin"] = {{"converged", slices.converged},
                    {"covered_by_centre_cell", slices.covered},
                    {"covered_by_every_cell", slices.covered_by_every}};
  }
  outputs.write("run.json", run.dump(1) + "\n");
  outputs.commit();

  std::cout << "certify '" << base.name << "': " << to_string(cert.verdict) << " (" << cert.detail
            << ")\n";
  for (std::size_t k = 0; k < cert.cells.size(); ++k) {
    const ServoCertificate& c = cert.cells[k];
    std::cout << "  cell " << k << ":";
    for (const auto& p : c.parameters) std::cout << " [" << p.lower << ", " << p.upper << "]";
    std::cout << "  c = " << c.result.level << " of bound " << c.result.falsification_bound << " ("
              << level_fraction_of(c) << "; confirmed bound "
              << (std::isfinite(c.confirmed_bound) ? std::to_string(c.confirmed_bound)
                                                   : std::string("none"))
              << ", " << c.P_method << ")\n";
  }
  std::cout << "  cells tried: " << cert.cells_tried << ", work " << cert.work << ", time "
            << cert.seconds << " s\n";
  if (!coverage.empty()) std::cout << "  basin:       " << coverage << "\n";
  std::cout << "  outputs:     " << outputs.listing() << std::endl;
  return cert.verdict == CertifyVerdict::kCertified ? 0 : 1;
}

int run(const CertifyCli& cli) {
  const Scenario base = cli.input.load();
  const std::vector<ServoParameterRange> ranges = parse_servo_parameter_ranges(cli.params);
  ServoCertifyOptions options = cli.options;
  check_certify_options(options.certify);
  const std::string out = cli.out.or_default("results/" + output_name(base.name) + "-certify");
  CommandOutputs::probe(out, "certify");
  if (cli.cells > 0) return run_cells(cli, base, ranges, out);

  if (!cli.quiet)
    options.certify.progress = [](const std::string& line) {
      std::cerr << "certify: " << line << "\n";
    };
  if (!cli.quiet)
    std::cerr << "certify: falsification, then branch and bound (budget "
              << budget_text(options.certify) << ")\n";
  const ServoCertificate cert = certify_servo(base, ranges, options);
  const CertifyResult& r = cert.result;

  CommandOutputs outputs(out, "certify");
  outputs.write("certificate.json", certificate_json(cert));
  certificate_parts::json run_record = certificate_parts::run_record(r, cert.seconds);
  outputs.write("scenario.toml", scenario_to_toml(base));
  std::string coverage;
  if (!cli.no_plot) {
    const BasinSlices slices =
        write_basin_slices(outputs, cert, {}, base, ranges, cli.slice_points, cli.quiet);
    coverage = coverage_text(slices, false);
    run_record["basin"] = {{"converged", slices.converged}, {"covered", slices.covered}};
  }
  outputs.write("run.json", run_record.dump(1) + "\n");
  outputs.commit();

  std::cout << "certify '" << base.name << "': " << to_string(r.verdict);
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
    for (std::size_t k = 0; k < r.counterexamples.size(); ++k) {
      const Counterexample& c = r.counterexamples[k];
      std::cout << "  counterexample (" << to_string(c.kind) << "): V = " << c.V
                << ", dV/dt = " << c.Vdot << ", margin = " << c.margin << " at z = (";
      for (int i = 0; i < c.z.size(); ++i) std::cout << (i ? ", " : "") << c.z(i);
      std::cout << ")\n";
      if (k < cert.counterexample_checks.size())
        std::cout << "    full pose: "
                  << (cert.counterexample_checks[k].confirmed ? "confirmed" : "NOT confirmed")
                  << ": " << cert.counterexample_checks[k].detail << "\n";
    }
    std::cout << "  falsification bound confirmed by the full-pose simulator: "
              << (std::isfinite(cert.confirmed_bound) ? std::to_string(cert.confirmed_bound)
                                                      : std::string("none"))
              << "\n";
  }
  if (!coverage.empty()) std::cout << "  basin:       " << coverage << "\n";
  std::cout << "  outputs:     " << outputs.listing() << std::endl;
  return r.verdict == CertifyVerdict::kCertified ? 0 : 1;
}

struct CheckCli {
  std::string file;
  int threads = 0;
  int samples = 2;
  bool first_failure = false;
  bool quiet = false;
};

int run_check(const CheckCli& cli) {
  const std::string text = read_text_file(cli.file);
  CheckOptions o;
  o.threads = cli.threads;
  o.progress = !cli.quiet;
  o.stop_at_first_failure = cli.first_failure;
  o.samples_per_leaf = cli.samples;
  const CheckResult r = check_certificate(text, o);
  std::cout << "check-certificate '" << cli.file << "': " << (r.ok ? "passed" : "FAILED") << " ("
            << (r.system.empty() ? "" : r.system + ", ") << r.shell_leaves << " shell leaves, "
            << r.local_leaves << " local leaves, " << r.evaluations << " boxes evaluated, "
            << r.samples << " samples, " << r.seconds << " s)\n";
  for (const std::string& f : r.failures) std::cout << "  failure: " << f << "\n";
  if (r.failed > long(r.failures.size()))
    std::cout << "  ... " << r.failed - long(r.failures.size()) << " more failures\n";
  return r.ok ? 0 : 1;
}

const Command<CertifyCli> kCertify(
    "certify",
    "Prove a region of attraction {V <= c} of the planar loop for every parameter in a box "
    "(interval branch and bound); writes certificate.json, scenario.toml, basin_slices.csv, "
    "certificate.png",
    [](CLI::App* sub, CertifyCli* cli) {
      add_scenario_input(*sub, cli->input);
      add_repeated_option(*sub, "--param", cli->params,
                          "Parameter box: errors.fx_scale, errors.fy_scale, errors.u0_offset, "
                          "errors.v0_offset, controller.gain",
                          "KEY=LO:HI");
      add_enum_option(*sub, "--lyapunov", cli->options.kind,
                      "Candidate: quadratic (Lyapunov equation) or error (|e|^2)");
      add_budget_options(*sub, cli->options.certify);
      sub->add_option("--level", cli->options.certify.level,
                      "Certify this level c (refused if anything fails) instead of the largest")
          ->type_name("C");
      sub->add_option("--threads", cli->options.certify.threads,
                      "Threads of the branch and bound (default 0: all cores; the result does not "
                      "depend on it)")
          ->type_name("T");
      sub->add_flag("--improve", cli->options.improve, "Improve the quadratic P by NLopt first");
      add_enum_option(*sub, "--p-choice", cli->options.p_choice,
                      "The quadratic candidate's P: auto (the centre's Lyapunov P when it decays "
                      "on every sampled linearisation, else robust), centre, robust (NLopt), sdp "
                      "(the largest common decay rate, CSDP), shape (the largest level set that "
                      "decays and avoids the sampled failures, CSDP)");
      CLI::Option* cells =
          sub->add_option("--cells", cli->cells,
                          "Cut the parameter box into at most N cells, each certified with its "
                          "own P at --cell-fraction of its falsification bound (docs/certify.md "
                          "section 9); the budget then applies to each cell")
              ->type_name("N")
              ->check(CLI::Range(1, 1000000));
      sub->add_option("--cell-fraction", cli->cell_fraction,
                      "With --cells: each cell's level as a fraction of its bound (default 0.9)")
          ->type_name("F")
          ->check(CLI::Range(1e-6, 1.0))
          ->needs(cells);
      sub->add_option("--cell-grid", cli->cell_grid,
                      "With --cells: halve every parameter K times before certifying (2^(K m) "
                      "cells to start from; default 0)")
          ->type_name("K")
          ->check(CLI::Range(0, 8))
          ->needs(cells);
      sub->add_option("--cell-depth", cli->cell_depth,
                      "With --cells: splits from the box to a cell at most (default 12)")
          ->type_name("D")
          ->check(CLI::Range(0, 64))
          ->needs(cells);
      sub->add_option("--slice-points", cli->slice_points, "Basin slice grid size (default 15)")
          ->type_name("N")
          ->check(CLI::Range(2, 200));
      add_out_option(*sub, cli->out, "results/<scenario name>-certify");
      add_no_plot_flag(*sub, cli->no_plot, "basin_slices.csv and certificate.png");
      add_quiet_flag(*sub, cli->quiet);
    },
    [](CertifyCli* cli) { return run(*cli); });

// slvs certify-field: a polynomial vector field (certify_polynomial.hpp) from a JSON file
//   {"system": {"kind": "polynomial", "states": n, "field": [...]},
//    "candidate": {"P": [[...]], "center": [...]}, "search": {"lower": [...], "upper": [...]}}
// certified like the servo; writes DIR/certificate.json and run.json.
struct FieldCli {
  std::string file;
  OutputOption out;
  bool quiet = false;
  // --budget, --max-boxes, --level, --eps, --threads bound here; threads default to 0 (all
  // cores), and the level starts 0.1 % below the falsification bound.
  CertifyOptions options = [] {
    CertifyOptions o;
    o.threads = 0;
    o.level_margin = 1e-3;
    return o;
  }();
};

int run_field(const FieldCli& cli) {
  nlohmann::json spec;
  try {
    spec = nlohmann::json::parse(read_text_file(cli.file));
  } catch (const nlohmann::json::parse_error& e) {
    throw AnalysisError(cli.file + ": not JSON: " + e.what());
  }
  PolynomialFieldSpec input;
  try {
    input = polynomial_field_spec_from_json(spec);
  } catch (const std::runtime_error& e) {
    throw AnalysisError(cli.file + ": " + e.what());
  }
  CertifyOptions o = cli.options;
  check_certify_options(o);
  if (!cli.quiet)
    o.progress = [](const std::string& line) { std::cerr << "certify-field: " << line << "\n"; };
  const std::string out = cli.out.or_default("results/field-certify");
  CommandOutputs::probe(out, "certify-field");
  const PolynomialCertificate cert =
      certify_polynomial(input.field, Box(input.lower, input.upper), input.P, input.center, o);
  CommandOutputs outputs(out, "certify-field");
  outputs.write("certificate.json", polynomial_certificate_json(cert));
  outputs.write("run.json", run_json(cert.result, cert.seconds));
  outputs.commit();
  const CertifyResult& r = cert.result;
  std::cout << "certify-field '" << cli.file << "': " << to_string(r.verdict);
  if (!r.detail.empty()) std::cout << " (" << r.detail << ")";
  std::cout << "\n  level c:     " << r.level << "  (eps " << r.eps
            << ")\n  leaves:      " << r.stats.leaves << " shell, " << r.stats.local
            << " local\n  outputs:     " << outputs.listing() << std::endl;
  return r.verdict == CertifyVerdict::kCertified ? 0 : 1;
}

const Command<FieldCli> kCertifyField(
    "certify-field",
    "Prove a region of attraction {V <= c} of a polynomial vector field (JSON file); writes "
    "certificate.json and run.json",
    [](CLI::App* sub, FieldCli* cli) {
      sub->add_option("--field", cli->file, "Field, candidate and search box (JSON)")
          ->type_name("FILE")
          ->required();
      add_budget_options(*sub, cli->options);
      sub->add_option("--level", cli->options.level, "Certify this level c")->type_name("C");
      sub->add_option("--eps", cli->options.eps, "Inner level eps")->type_name("EPS");
      sub->add_option("--threads", cli->options.threads, "Threads (default 0: all cores)")
          ->type_name("T");
      add_out_option(*sub, cli->out, "results/field-certify");
      add_quiet_flag(*sub, cli->quiet);
    },
    [](FieldCli* cli) { return run_field(*cli); });

const Command<CheckCli> kCheck(
    "check-certificate",
    "Re-verify every box of a certificate.json independently (MPFI); exit 1 on any failure",
    [](CLI::App* sub, CheckCli* cli) {
      sub->add_option("file", cli->file, "certificate.json")->type_name("FILE")->required();
      sub->add_option("--threads", cli->threads, "OpenMP threads (default: all cores)")
          ->type_name("T")
          ->check(CLI::Range(1, 4096));
      sub->add_option("--samples", cli->samples,
                      "Oracle points per leaf (full-pose simulator; default 2, 0 = none)")
          ->type_name("N")
          ->check(CLI::Range(0, 64));
      sub->add_flag("--first-failure", cli->first_failure, "Stop at the first failure");
      add_quiet_flag(*sub, cli->quiet);
    },
    [](CheckCli* cli) { return run_check(*cli); });

}  // namespace
}  // namespace slvs::cli
