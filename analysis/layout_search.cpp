// optimise_layout (layout.hpp): the NLopt search over laser layouts, multistart from the nominal
// cross, a regular polygon and seeded random layouts.
#include <slvs/analysis/layout.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/solvers/nlopt_problem.hpp>

namespace slvs::inline analysis {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string violation_summary(const LayoutProblem& p, const LayoutEvaluation& ev) {
  std::ostringstream os;
  os << "image margin " << ev.image_margin_px << " px (needs >= " << p.image_margin_px
     << "), spot separation " << ev.min_separation_px << " px (needs >= " << p.min_separation_px
     << "), origin radius " << ev.max_origin_radius << " m (<= " << p.mount_radius
     << "), direction tilt " << ev.max_direction_tilt_deg << " deg (<= " << p.max_tilt_deg << ")";
  if (p.min_origin_separation > 0)
    os << ", origin distance " << ev.min_origin_distance << " m (>= " << p.min_origin_separation
       << ")";
  return os.str();
}

}  // namespace

LayoutResult optimise_layout(const LayoutEvaluator& evaluator, const LayoutSearchOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  const LayoutProblem& p = evaluator.problem();
  if (options.starts < 0) throw LayoutError("starts: must be >= 0");
  if (!options.global_stage && !options.local_stage)
    throw LayoutError("search: both the global and the local stage are off");
  if (options.global_stage && !solvers::is_global(options.global_algorithm))
    throw LayoutError("global algorithm: " + solvers::algorithm_id(options.global_algorithm) +
                      " is not a global algorithm");
  if (options.local_stage && solvers::is_global(options.local_algorithm))
    throw LayoutError("local algorithm: " + solvers::algorithm_id(options.local_algorithm) +
                      " is a global algorithm");
  if (options.global_evaluations <= 0 || options.local_evaluations <= 0)
    throw LayoutError("evaluations: budgets must be > 0");
  if (!(options.max_seconds >= 0) || !std::isfinite(options.max_seconds))
    throw LayoutError("max_seconds: must be >= 0 (0 = no limit)");

  const int dim = evaluator.dimension();
  const int m = evaluator.constraint_count();
  solvers::NloptProblem problem;
  problem.lower.assign(dim, -1.0);
  problem.upper.assign(dim, 1.0);
  problem.constraints = m;
  problem.feasibility_tolerance = kLayoutFeasibilityTolerance;
  auto eval_point = [&](const std::vector<double>& z, double& f, std::vector<double>& c) {
    const LayoutEvaluation ev = evaluator.evaluate(evaluator.decode(z));
    f = ev.objective;
    for (int i = 0; i < m; ++i) c[i] = ev.constraints[i];
  };
  problem.function = [&](const std::vector<double>& z, bool gradients,
                         solvers::NloptEvaluation& out) {
    eval_point(z, out.f, out.c);
    if (!gradients) return;
    // Forward differences (LD_* local algorithms): the terms have no analytic gradient.
    const double h = 1e-6;
    std::vector<double> zh = z, ch(m);
    for (int j = 0; j < dim; ++j) {
      zh[j] = z[j] + (z[j] + h <= 1.0 ? h : -h);
      const double step = zh[j] - z[j];
      double fh = 0.0;
      eval_point(zh, fh, ch);
      out.grad[j] = (fh - out.f) / step;
      for (int i = 0; i < m; ++i) out.jac[std::size_t(i) * dim + j] = (ch[i] - out.c[i]) / step;
      zh[j] = z[j];
    }
  };

  LayoutResult result;
  struct Candidate {
    std::vector<double> z;
    double f;
    double seconds;  // when it was found (end of its stage)
  };
  std::vector<Candidate> candidates;
  std::optional<std::vector<double>> least_z;
  double least_violation = kInf;
  auto note = [&](const solvers::NloptResult& r) {
    result.evaluations += r.evaluations;
    if (r.feasible)
      candidates.push_back({r.x, r.f, elapsed()});
    else if (r.max_violation < least_violation)
      least_violation = r.max_violation, least_z = r.x;
  };
  auto remaining = [&]() -> double {
    if (options.max_seconds <= 0) return 0.0;
    return std::max(1e-3, options.max_seconds - elapsed());
  };
  auto out_of_time = [&] { return options.max_seconds > 0 && elapsed() >= options.max_seconds; };
  auto run = [&](nlopt::algorithm algorithm, long budget, const std::vector<double>& x0,
                 unsigned long seed, const std::string& label) {
    solvers::NloptOptions o;
    o.algorithm = algorithm;
    o.max_evaluations = budget;
    o.max_seconds = remaining();
    o.seed = seed;
    o.constraint_mode = solvers::ConstraintMode::kAuto;
    o.penalty_weight = 100.0;
    if (!solvers::is_global(algorithm)) {
      o.xtol_rel = 1e-7;
      o.ftol_rel = 1e-10;
      o.initial_step.assign(dim, 0.05);
    }
    if (options.progress) {
      o.progress = [&, label, budget](const solvers::NloptProgress& pr) {
        std::ostringstream os;
        os << label << ": " << pr.evaluations << "/" << budget << " evaluations, ";
        if (pr.have_feasible)
          os << "best feasible J = " << pr.best_f;
        else
          os << "no feasible point yet";
        os << ", " << int(elapsed()) << " s";
        options.progress(os.str());
      };
    }
    solvers::NloptResult r = solvers::minimise(problem, x0, o);
    if (r.code == nlopt::MAXTIME_REACHED) result.time_limited = true;
    return r;
  };

  // Symmetric stage (general problems): its best layout becomes a starting point.
  std::optional<std::vector<double>> z_sym;
  if (!p.symmetric && options.symmetric_seed && options.local_stage) {
    LayoutProblem q = p;
    q.symmetric = true;
    const LayoutEvaluator symmetric(q);
    LayoutSearchOptions so = options;
    so.symmetric_seed = false;
    so.max_seconds = options.max_seconds / 4;  // a quarter of the time budget (0: none)
    if (options.progress)
      so.progress = [&](const std::string& m) { options.progress("symmetric stage: " + m); };
    try {
      const LayoutResult r = optimise_layout(symmetric, so);
      z_sym = evaluator.encode(r.sensor);
      result.symmetric_objective = r.evaluation.objective;
      result.symmetric_evaluations = r.evaluations;
      result.symmetric_seconds = r.seconds;
      result.evaluations += r.evaluations;
      result.time_limited = result.time_limited || r.time_limited;
    } catch (const LayoutError&) {
      // No feasible symmetric layout: the general search goes on without it.
    }
  }

  const std::vector<double> z_ref = evaluator.encode(evaluator.regular_polygon());
  const int total_starts = options.starts + (options.local_stage && options.polish_reference) +
                           (z_sym.has_value() ? 1 : 0);
  int index = 0;
  // A local polish of one given layout (the symmetric stage's best, or the regular N-gon).
  auto polish = [&](const std::vector<double>& z, LayoutStartKind kind, const std::string& label) {
    ++index;
    const auto ts = Clock::now();
    LayoutStartReport rep;
    rep.kind = kind;
    const solvers::NloptResult r =
        run(options.local_algorithm, options.local_evaluations, z, options.seed * 1000,
            "start " + std::to_string(index) + "/" + std::to_string(total_starts) + " " +
                solvers::algorithm_id(options.local_algorithm) + " (" + label + ")");
    note(r);
    rep.nlopt_seed = options.seed * 1000;
    rep.objective = r.f;
    rep.feasible = r.feasible;
    rep.local_code = r.code_name;
    rep.evaluations = r.evaluations;
    rep.seconds = std::chrono::duration<double>(Clock::now() - ts).count();
    result.starts.push_back(rep);
    if (options.progress)
      options.progress("start " + std::to_string(index) + " (" + to_string(kind) +
                       " polish): J = " + layout_number_text(r.f) +
                       (r.feasible ? " feasible" : " infeasible"));
  };
  if (z_sym && !out_of_time()) polish(*z_sym, LayoutStartKind::kSymmetric, "symmetric best");
  if (options.local_stage && options.polish_reference)
    polish(z_ref, LayoutStartKind::kReference, "reference");
  for (int k = 1; k <= options.starts && !out_of_time(); ++k) {
    ++index;
    const auto ts = Clock::now();
    LayoutStartReport rep;
    rep.kind = LayoutStartKind::kGlobal;
    rep.nlopt_seed = options.seed * 1000 + k;
    std::mt19937_64 rng(rep.nlopt_seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> x0(dim);
    for (double& v : x0) v = u(rng);
    const std::string label = "start " + std::to_string(index) + "/" + std::to_string(total_starts);
    std::vector<double> z = x0;
    if (options.global_stage) {
      const solvers::NloptResult g =
          run(options.global_algorithm, options.global_evaluations, x0, rep.nlopt_seed,
              label + " " + solvers::algorithm_id(options.global_algorithm));
      note(g);
      result.constraint_handling = g.constraints_native ? "native" : "penalty";
      rep.global_objective = g.f;
      rep.global_feasible = g.feasible;
      rep.global_code = g.code_name;
      rep.evaluations += g.evaluations;
      rep.objective = g.f;
      rep.feasible = g.feasible;
      z = g.x;
    }
    if (options.local_stage && !out_of_time()) {
      const solvers::NloptResult l =
          run(options.local_algorithm, options.local_evaluations, z, rep.nlopt_seed,
              label + " " + solvers::algorithm_id(options.local_algorithm));
      note(l);
      if (result.constraint_handling.empty())
        result.constraint_handling = l.constraints_native ? "native" : "penalty";
      rep.local_code = l.code_name;
      rep.evaluations += l.evaluations;
      if (l.feasible && (!rep.feasible || l.f <= rep.objective)) {
        rep.objective = l.f;
        rep.feasible = true;
      }
    }
    rep.seconds = std::chrono::duration<double>(Clock::now() - ts).count();
    result.starts.push_back(rep);
    if (options.progress)
      options.progress(label + " done: J = " + layout_number_text(rep.objective) +
                       (rep.feasible ? " feasible" : " infeasible") + ", " +
                       std::to_string(rep.evaluations) + " evaluations, " +
                       layout_number_text(std::round(rep.seconds * 10) / 10) + " s");
  }
  if (result.constraint_handling.empty()) result.constraint_handling = "native";

  // The best feasible candidate, re-checked on the sensor read back from its scenario TOML.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.f < b.f; });
  for (const Candidate& c : candidates) {
    const std::string toml = scenario_to_toml(evaluator.scenario_with(evaluator.decode(c.z)));
    const LaserSensor<double> sensor = LayoutEvaluator::sensor_of(parse_scenario(toml));
    LayoutEvaluation ev = evaluator.evaluate(sensor, true, true);
    ++result.evaluations;
    if (!ev.feasible) continue;
    result.sensor = sensor;
    result.scenario_toml = toml;
    result.evaluation = std::move(ev);
    result.seconds = elapsed();
    result.seconds_to_best = c.seconds;
    return result;
  }
  std::string why = "no feasible layout found";
  if (least_z) why += ": " + violation_summary(p, evaluator.evaluate(evaluator.decode(*least_z)));
  throw LayoutError(why);
}

}  // namespace slvs::inline analysis
