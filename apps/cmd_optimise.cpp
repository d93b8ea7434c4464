// slvs optimise: laser layout design (analysis/layout.hpp, docs/layout.md).
//
//   slvs optimise --scenario FILE [--lasers N] --objective NAME[=WEIGHT] [--objective ...]
//                 [--features plane3d|points] [--symmetric] [--radius R] [--max-tilt DEG] ...
//                 [--seed S] [--out DIR] [--set KEY=VALUE ...] [--no-plot] [--quiet]
//
// Writes DIR/layout.toml (the input scenario with the optimised explicit sensor and the feature
// set it needs: `slvs simulate --scenario DIR/layout.toml` runs it), DIR/report.json (objective
// terms of the best layout next to the nominal cross, constraint margins, search statistics) and
// DIR/layout.png (mount and image views), all at once at the end (StagedDirectory). Progress
// goes to stderr about once a second when stderr is a terminal or with --progress (never with
// --quiet), so that an error stays one line.
#include <unistd.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include <slvs/analysis/layout.hpp>
#include <slvs/io/output_files.hpp>
#include <slvs/io/plot_script.hpp>
#include <slvs/scenario/scenario_toml.hpp>

#include "command_options.hpp"
#include "command_registry.hpp"
#include "commands.hpp"
#include "json_output.hpp"
#include "plot.hpp"

namespace slvs::cli {

std::string_view layout_plot_script();  // apps/layout_plot.py, embedded at build time

namespace {

using json = nlohmann::ordered_json;

struct OptimiseCli {
  ScenarioInput input;
  std::vector<std::string> objectives;
  OutputOption out;
  std::string features;
  // Bound straight into the problem and the search (checked there: LayoutEvaluator,
  // optimise_layout); the command's defaults differ from the library's in the search budget.
  LayoutProblem problem;
  LayoutSearchOptions search = [] {
    LayoutSearchOptions s;
    s.starts = 2;
    s.local_evaluations = 1000;
    return s;
  }();
  std::string global = "isres", local = "cobyla";
  bool no_plot = false, quiet = false, progress = false;
  CLI::Option* min_depth_option = nullptr;
  CLI::Option* max_depth_option = nullptr;
  CLI::Option* convergence_tilt_option = nullptr;
};

std::optional<nlopt::algorithm> parse_algorithm(const std::string& name) {
  static const std::vector<std::pair<std::string, nlopt::algorithm>> aliases = {
      {"isres", nlopt::GN_ISRES},     {"direct_l", nlopt::GN_DIRECT_L},
      {"direct", nlopt::GN_DIRECT_L}, {"mlsl", nlopt::GN_MLSL_LDS},
      {"crs", nlopt::GN_CRS2_LM},     {"esch", nlopt::GN_ESCH},
      {"cobyla", nlopt::LN_COBYLA},   {"bobyqa", nlopt::LN_BOBYQA},
      {"sbplx", nlopt::LN_SBPLX},     {"neldermead", nlopt::LN_NELDERMEAD},
      {"slsqp", nlopt::LD_SLSQP},     {"mma", nlopt::LD_MMA}};
  for (const auto& [alias, a] : aliases)
    if (name == alias) return a;
  return solvers::algorithm_from_id(name);
}

std::vector<WeightedObjective> parse_objectives(const std::vector<std::string>& specs) {
  std::vector<WeightedObjective> out;
  for (const std::string& spec : specs) {
    const auto eq = spec.find('=');
    const std::string name = spec.substr(0, eq);
    const auto objective = enum_from_string<LayoutObjective>(name);
    if (!objective)
      throw CliError("--objective: unknown objective \"" + name +
                     "\" (expected one of: " + enum_names<LayoutObjective>() + ")");
    double weight = 1.0;
    if (eq != std::string::npos) {
      const std::string w = spec.substr(eq + 1);
      std::size_t used = 0;
      try {
        weight = std::stod(w, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != w.size() || w.empty() || !std::isfinite(weight) || weight <= 0)
        throw CliError("--objective " + name + ": the weight must be a number > 0, got \"" + w +
                       "\"");
    }
    for (const auto& o : out)
      if (o.objective == *objective) throw CliError("--objective: " + name + " given twice");
    out.push_back({*objective, weight});
  }
  if (out.empty()) throw CliError("--objective: give at least one objective");
  return out;
}

json vec3(const Eigen::Vector3d& v) {
  return json_vector(v);
}

json layout_json(const LaserSensor<double>& sensor, const LayoutEvaluation& ev) {
  json lasers = json::array();
  for (const auto& l : sensor) {
    const Eigen::Vector3d u = l.direction.normalized();
    lasers.push_back({{"origin", vec3(l.origin)},
                      {"direction", vec3(l.direction)},
                      {"tilt_deg", json_number(std::atan2(u.head<2>().norm(), u.z()) / kDegToRad)},
                      {"azimuth_deg", json_number(std::atan2(u.y(), u.x()) / kDegToRad)}});
  }
  json terms = json::object();
  for (int i = 0; i < kLayoutObjectiveCount; ++i)
    terms[to_string(LayoutObjective(i))] = json_number(ev.terms[i]);
  json sv = json::array();
  for (const double s : ev.singular_values) sv.push_back(json_number(s));
  json spots = json::array();
  for (const auto& s : ev.spots) {
    json px = json::array();
    for (const auto& p : s.pixels)
      px.push_back(p ? json{json_number(p->x()), json_number(p->y())} : json(nullptr));
    spots.push_back({{"label", s.label}, {"pixels", px}});
  }
  return {{"lasers", lasers},
          {"objective", json_number(ev.objective)},
          {"terms", terms},
          {"details",
           {{"conditioning_ratio", json_number(ev.conditioning)},
            {"singular_values", sv},
            {"noise_tilt_std_deg", json_number(ev.noise_tilt_std_deg)},
            {"noise_depth_std_mm", json_number(ev.noise_depth_std_mm)},
            {"worst_tilt_deg", json_number(ev.worst_tilt_deg)},
            {"worst_tilt_sample", ev.worst_tilt_sample},
            {"tilt_equilibria", ev.tilt_samples},
            {"tilt_failures", ev.tilt_failures},
            {"convergence_runs", ev.convergence_runs},
            {"converged_runs", ev.converged_runs},
            {"convergence_horizon", json_number(ev.convergence_horizon)},
            {"mean_residual_tilt_deg", json_number(ev.mean_residual_tilt_deg)},
            {"mean_residual_depth_mm", json_number(ev.mean_residual_depth_mm)}}},
          {"constraint_margins",
           {{"feasible", ev.feasible},
            {"max_violation", json_number(ev.max_violation)},
            {"image_margin_px", json_number(ev.image_margin_px)},
            {"min_separation_px", json_number(ev.min_separation_px)},
            {"max_origin_radius", json_number(ev.max_origin_radius)},
            {"max_direction_tilt_deg", json_number(ev.max_direction_tilt_deg)},
            {"min_origin_distance", json_number(ev.min_origin_distance)}}},
          {"spots", spots}};
}

std::string fmt(double v) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

int run_optimise(OptimiseCli& o) {
  Scenario scenario = o.input.load();
  LayoutProblem p = o.problem;
  p.objectives = parse_objectives(o.objectives);
  std::string features_note;
  if (o.features.empty()) {
    const bool general = scenario.task.features == FeatureSetKind::kPlane3d ||
                         scenario.task.features == FeatureSetKind::kPoints;
    p.features = general ? scenario.task.features : FeatureSetKind::kPoints;
    features_note = general
                        ? "the scenario's set"
                        : std::string("points: the scenario's ") +
                              to_string(scenario.task.features) + " set needs the 4-laser cross";
  } else {
    const auto kind = enum_from_string<FeatureSetKind>(o.features);
    if (!kind || (*kind != FeatureSetKind::kPlane3d && *kind != FeatureSetKind::kPoints))
      throw CliError(
          "--features: must be plane3d or points (the sets that accept any layout), got \"" +
          o.features + "\"");
    p.features = *kind;
    features_note = "--features";
  }
  const double Zs = scenario.task.desired_depth;
  p.scenario = scenario;
  // Defaults that depend on the scenario or on another option.
  if (o.min_depth_option->count() == 0) p.min_depth = 0.7 * Zs;
  if (o.max_depth_option->count() == 0) p.max_depth = 1.5 * Zs;
  if (o.convergence_tilt_option->count() == 0) p.convergence_tilt_deg = p.plane_tilt_deg;

  LayoutSearchOptions s = o.search;
  s.global_stage = o.global != "none";
  s.local_stage = o.local != "none";
  if (s.global_stage) {
    const auto a = parse_algorithm(o.global);
    if (!a || !solvers::is_global(*a))
      throw CliError("--global: unknown global algorithm \"" + o.global +
                     "\" (isres, direct_l, mlsl, crs, esch, none, or an NLopt G* name)");
    s.global_algorithm = *a;
  }
  if (s.local_stage) {
    const auto a = parse_algorithm(o.local);
    if (!a || solvers::is_global(*a))
      throw CliError(
          "--local: unknown local algorithm \"" + o.local +
          "\" (cobyla, bobyqa, sbplx, neldermead, slsqp, mma, none, or an NLopt L* name)");
    s.local_algorithm = *a;
  }
  if (!s.global_stage && !s.local_stage)
    throw CliError("--global none --local none: nothing to run");
  // Progress only where someone watches (a terminal) or when asked: an error stays one line.
  if (!o.quiet && (o.progress || ::isatty(STDERR_FILENO)))
    s.progress = [](const std::string& m) { std::cerr << "optimise: " << m << std::endl; };

  const LayoutEvaluator evaluator(p);  // validates the settings
  const std::string out = o.out.or_default("results/optimise-" + output_name(scenario.name));
  // Staged before the search, so that a bad --out fails at once; removed on any error.
  CommandOutputs outputs(out, "optimise");
  const LayoutResult r = optimise_layout(evaluator, s);

  // The layout scenario must run as it is written.
  const Scenario layout_scenario = parse_scenario(r.scenario_toml, {}, "layout.toml");
  try {
    (void)build_servo_system(layout_scenario);
  } catch (const std::exception& e) {
    throw CliError(std::string("the optimised layout cannot run the scenario: ") + e.what());
  }

  const LaserSensor<double> cross = evaluator.nominal_cross();
  const LayoutEvaluation cross_ev = evaluator.evaluate(cross, true, true);
  std::optional<LayoutEvaluation> polygon_ev;
  if (p.lasers != 4) polygon_ev = evaluator.evaluate(evaluator.regular_polygon(), true, true);

  json objective = json::array();
  for (const auto& w : p.objectives)
    objective.push_back({{"name", to_string(w.objective)}, {"weight", w.weight}});
  json comparison = json::array();
  for (int i = 0; i < kLayoutObjectiveCount; ++i) {
    json row = {{"term", to_string(LayoutObjective(i))},
                {"best", json_number(r.evaluation.terms[i])},
                {"nominal_cross", json_number(cross_ev.terms[i])}};
    if (polygon_ev) row["regular_polygon"] = json_number(polygon_ev->terms[i]);
    comparison.push_back(row);
  }
  json samples = json::array();
  for (const auto& smp : evaluator.samples())
    samples.push_back({{"label", smp.label},
                       {"alpha", json_number(smp.plane.alpha)},
                       {"beta", json_number(smp.plane.beta)},
                       {"gamma", json_number(smp.plane.gamma)}});
  json starts = json::array();
  for (const auto& st : r.starts)
    starts.push_back({{"kind", to_string(st.kind)},
                      {"nlopt_seed", st.nlopt_seed},
                      {"global_objective", st.kind == LayoutStartKind::kGlobal && s.global_stage
                                               ? json_number(st.global_objective)
                                               : json(nullptr)},
                      {"global_feasible", st.global_feasible},
                      {"global_code", st.global_code},
                      {"objective", json_number(st.objective)},
                      {"feasible", st.feasible},
                      {"local_code", st.local_code},
                      {"evaluations", st.evaluations},
                      {"seconds", json_number(st.seconds)}});
  json report = {
      {"command", "optimise"},
      {"scenario", scenario.name},
      {"scenario_file", o.input.file},
      {"lasers", p.lasers},
      {"features", to_string(p.features)},
      {"features_choice", features_note},
      {"symmetric", p.symmetric},
      {"objective", objective},
      {"objective_value", json_number(r.evaluation.objective)},
      {"comparison", comparison},
      {"best", layout_json(r.sensor, r.evaluation)},
      {"nominal_cross", layout_json(cross, cross_ev)},
      {"regular_polygon",
       polygon_ev ? layout_json(evaluator.regular_polygon(), *polygon_ev) : json(nullptr)},
      {"design_space",
       {{"mount_radius", p.mount_radius},
        {"mount_z", p.mount_z},
        {"max_tilt_deg", p.max_tilt_deg},
        {"variables", evaluator.dimension()}}},
      {"constraints",
       {{"min_depth", p.min_depth},
        {"max_depth", p.max_depth},
        {"desired_depth", Zs},
        {"plane_tilt_deg", p.plane_tilt_deg},
        {"tilt_azimuths", p.tilt_azimuths},
        {"image_margin_px", p.image_margin_px},
        {"min_separation_px", p.min_separation_px},
        {"min_origin_separation", p.min_origin_separation},
        {"count", evaluator.constraint_count()},
        {"samples", samples}}},
      {"settings",
       {{"noise_px", p.noise_px},
        {"box_rotation_deg", p.box_rotation_deg},
        {"box_translation", p.box_translation},
        {"box_focal", p.box_focal},
        {"box_principal_px", p.box_principal_px},
        {"convergence_tilt_deg", p.convergence_tilt_deg},
        {"convergence_azimuths", p.convergence_azimuths},
        {"convergence_time_constants", p.convergence_time_constants}}},
      {"camera", {{"width", scenario.camera.width}, {"height", scenario.camera.height}}},
      {"search",
       {{"global_algorithm",
         s.global_stage ? json(solvers::algorithm_id(s.global_algorithm)) : json(nullptr)},
        {"local_algorithm",
         s.local_stage ? json(solvers::algorithm_id(s.local_algorithm)) : json(nullptr)},
        {"constraint_handling", r.constraint_handling},
        {"seed", s.seed},
        {"starts_requested", s.starts},
        {"global_evaluations_per_start", s.global_evaluations},
        {"local_evaluations_per_start", s.local_evaluations},
        {"max_seconds", s.max_seconds},
        {"symmetric_seed", s.symmetric_seed && !p.symmetric},
        {"symmetric_stage_objective",
         r.symmetric_objective ? json_number(*r.symmetric_objective) : json(nullptr)},
        {"symmetric_stage_evaluations", r.symmetric_evaluations},
        {"evaluations", r.evaluations},
        {"seconds", json_number(r.seconds)},
        {"seconds_to_best", json_number(r.seconds_to_best)},
        {"evaluations_per_second", json_number(r.seconds > 0 ? r.evaluations / r.seconds : 0.0)},
        {"time_limited", r.time_limited},
        {"starts", starts}}}};

  outputs.write("layout.toml", r.scenario_toml);
  outputs.write("report.json", report.dump(2) + "\n");
  if (!o.no_plot) {
    std::ostringstream title;
    title << scenario.name << ": " << p.lasers << " lasers, " << to_string(p.features)
          << ", J = " << fmt(r.evaluation.objective) << " (cross " << fmt(cross_ev.objective)
          << ")";
    outputs.plot(layout_plot_script(), {"report.json"}, "layout.png", {title.str()});
  }
  outputs.commit();

  std::ostream& os = std::cout;
  os << "optimise '" << scenario.name << "': " << p.lasers << " lasers"
     << (p.symmetric ? " (symmetric)" : "") << ", " << to_string(p.features) << " features\n";
  os << "  objective:    J = " << fmt(r.evaluation.objective) << " (nominal cross "
     << fmt(cross_ev.objective) << ")\n";
  for (int i = 0; i < kLayoutObjectiveCount; ++i) {
    std::string name = std::string(to_string(LayoutObjective(i))) + ":";
    name.resize(14, ' ');
    os << "  " << name << fmt(r.evaluation.terms[i]) << " (cross " << fmt(cross_ev.terms[i])
       << ")\n";
  }
  os << "  feasible:     yes (image margin " << fmt(r.evaluation.image_margin_px)
     << " px, separation " << fmt(r.evaluation.min_separation_px) << " px)\n";
  os << "  search:       " << r.evaluations << " evaluations in " << fmt(r.seconds) << " s, seed "
     << s.seed << (r.time_limited ? " (time limit reached)" : "") << "\n";
  os << "  outputs:      " << outputs.listing() << "\n";
  os.flush();
  return 0;
}

const Command<OptimiseCli> kOptimise(
    "optimise",
    "Optimise the laser layout (N lasers: origins on the mount, directions in a cone) for "
    "conditioning, decoupling, noise, worst-case tilt and/or convergence; writes layout.toml, "
    "report.json and layout.png",
    [](CLI::App* sub, OptimiseCli* o) {
      add_scenario_input(*sub, o->input, "Scenario file (TOML); its surface must be a plane");
      // Every option declared from here (the problem's and the search's fields) shows its field's
      // value as its default in --help.
      sub->option_defaults()->always_capture_default();
      sub->add_option("--lasers", o->problem.lasers, "Number of lasers N, 3 to 8");
      add_repeated_option(*sub, "--objective", o->objectives,
                          "Objective term NAME[=WEIGHT] (repeatable; J = sum of weight * term): "
                          "conditioning, decoupling, noise, worst_tilt, convergence",
                          "NAME[=W]")
          ->required();
      sub->add_option(
          "--features", o->features,
          "Feature set for the layout: plane3d or points (default: the scenario's when it "
          "is one of them, else points)");
      sub->add_flag("--symmetric", o->problem.symmetric,
                    "Rotational symmetry of order N (4 variables)");
      sub->add_option("--radius", o->problem.mount_radius,
                      "Mount radius R: origins inside this disc, m");
      sub->add_option("--mount-z", o->problem.mount_z,
                      "Origins on the plane z = this (camera frame), m");
      sub->add_option("--max-tilt", o->problem.max_tilt_deg,
                      "Directions inside the cone of this half-angle about the optical axis, deg");
      o->min_depth_option =
          sub->add_option("--min-depth", o->problem.min_depth, "Zmin of the image constraint, m")
              ->default_str("0.7 desired_depth");
      o->max_depth_option =
          sub->add_option("--max-depth", o->problem.max_depth, "Zmax of the image constraint, m")
              ->default_str("1.5 desired_depth");
      sub->add_option("--plane-tilt", o->problem.plane_tilt_deg,
                      "Plane tilts sampled by the image and separation constraints, deg");
      sub->add_option("--tilt-azimuths", o->problem.tilt_azimuths,
                      "Azimuths of the tilted samples");
      sub->add_option("--margin", o->problem.image_margin_px, "Image margin of every spot, px");
      sub->add_option("--separation", o->problem.min_separation_px, "Minimum spot separation, px");
      sub->add_option("--origin-separation", o->problem.min_origin_separation,
                      "Minimum distance between laser origins (housings), m; 0 = none");
      sub->add_option("--noise-px", o->problem.noise_px, "Pixel noise sigma of the noise term, px");
      sub->add_option("--box-rotation", o->problem.box_rotation_deg,
                      "worst_tilt box: sensor rotation error per axis, +- deg");
      sub->add_option("--box-translation", o->problem.box_translation,
                      "worst_tilt box: sensor translation error per axis, +- m");
      sub->add_option("--box-focal", o->problem.box_focal,
                      "worst_tilt box: focal scale error, +- relative");
      sub->add_option("--box-principal", o->problem.box_principal_px,
                      "worst_tilt box: principal point error per axis, +- px");
      o->convergence_tilt_option =
          sub->add_option("--convergence-tilt", o->problem.convergence_tilt_deg,
                          "convergence: initial tilt, deg")
              ->default_str("--plane-tilt");
      sub->add_option("--convergence-azimuths", o->problem.convergence_azimuths,
                      "convergence: azimuths of the initial tilts (at Zmin and Zmax)");
      sub->add_option("--convergence-horizon", o->problem.convergence_time_constants,
                      "convergence: the pose error is measured after this many time constants "
                      "1/controller.gain (at most simulation.t_final)");
      sub->add_option("--global", o->global,
                      "Global stage: isres, direct_l, mlsl, crs, esch, none, or an NLopt name");
      sub->add_option(
          "--local", o->local,
          "Local polish: cobyla, bobyqa, sbplx, neldermead, slsqp, mma, none, or an NLopt "
          "name");
      sub->add_option("--starts", o->search.starts, "Global + local runs (each with its own seed)");
      sub->add_option("--global-evals", o->search.global_evaluations, "Evaluations per global run");
      sub->add_option("--local-evals", o->search.local_evaluations, "Evaluations per local run");
      sub->add_option("--max-time", o->search.max_seconds,
                      "Time budget of the whole search, s (0 = none)");
      sub->add_flag_callback(
          "--no-symmetric-seed", [search = &o->search] { search->symmetric_seed = false; },
          "Do not seed a general search with the best symmetric layout");
      sub->add_option("--seed", o->search.seed, "Seed (NLopt and the random starting points)");
      add_out_option(*sub, o->out, "results/optimise-<scenario name>");
      add_no_plot_flag(*sub, o->no_plot, "layout.png");
      sub->add_flag("--progress", o->progress,
                    "Progress lines on stderr even when it is not a terminal (default: only then)");
      add_quiet_flag(*sub, o->quiet);
    },
    [](OptimiseCli* o) { return run_optimise(*o); });

}  // namespace
}  // namespace slvs::cli
