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
  int lasers = 4;
  bool symmetric = false;
  double radius = 0.15, mount_z = 0.0, max_tilt = 15.0;
  double min_depth = 0.0, max_depth = 0.0;  // 0: 0.7 Z*, 1.5 Z*
  double plane_tilt = 20.0;
  int tilt_azimuths = 8;
  double margin = 10.0, separation = 20.0, origin_separation = 0.02;
  double noise_px = 0.5;
  double box_rotation = 0.2, box_translation = 0.001, box_focal = 0.01, box_principal = 2.0;
  double convergence_tilt = -1.0;  // < 0: --plane-tilt
  int convergence_azimuths = 4;
  double convergence_horizon = 3.0;  // time constants 1 / gain
  std::string global = "isres", local = "cobyla";
  int starts = 2;
  long global_evals = 1500, local_evals = 1000;
  double max_time = 0.0;
  bool no_symmetric_seed = false;
  unsigned long seed = 1;
  bool no_plot = false, quiet = false, progress = false;
  CLI::Option* min_depth_option = nullptr;
  CLI::Option* max_depth_option = nullptr;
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
    const auto objective = layout_objective_from_string(name);
    if (!objective)
      throw CliError("--objective: unknown objective \"" + name +
                     "\" (expected one of: " + layout_objective_names() + ")");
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
  LayoutProblem p;
  p.objectives = parse_objectives(o.objectives);
  if (o.lasers < 3 || o.lasers > 8)
    throw CliError("--lasers: must be between 3 and 8, got " + std::to_string(o.lasers));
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
  p.lasers = o.lasers;
  p.symmetric = o.symmetric;
  p.mount_radius = o.radius;
  p.mount_z = o.mount_z;
  p.max_tilt_deg = o.max_tilt;
  p.min_depth = o.min_depth_option->count() ? o.min_depth : 0.7 * Zs;
  p.max_depth = o.max_depth_option->count() ? o.max_depth : 1.5 * Zs;
  p.plane_tilt_deg = o.plane_tilt;
  p.tilt_azimuths = o.tilt_azimuths;
  p.image_margin_px = o.margin;
  p.min_separation_px = o.separation;
  p.min_origin_separation = o.origin_separation;
  p.noise_px = o.noise_px;
  p.box_rotation_deg = o.box_rotation;
  p.box_translation = o.box_translation;
  p.box_focal = o.box_focal;
  p.box_principal_px = o.box_principal;
  p.convergence_tilt_deg = o.convergence_tilt < 0 ? o.plane_tilt : o.convergence_tilt;
  p.convergence_azimuths = o.convergence_azimuths;
  p.convergence_time_constants = o.convergence_horizon;

  LayoutSearchOptions s;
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
  if (o.starts < 0) throw CliError("--starts: must be >= 0, got " + std::to_string(o.starts));
  if (o.global_evals <= 0 || o.local_evals <= 0)
    throw CliError("--global-evals, --local-evals: must be > 0");
  if (!(o.max_time >= 0) || !std::isfinite(o.max_time))
    throw CliError("--max-time: must be >= 0 (0 = no limit)");
  s.starts = o.starts;
  s.global_evaluations = o.global_evals;
  s.local_evaluations = o.local_evals;
  s.max_seconds = o.max_time;
  s.seed = o.seed;
  s.symmetric_seed = !o.no_symmetric_seed;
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
    starts.push_back(
        {{"kind", st.kind},
         {"nlopt_seed", st.nlopt_seed},
         {"global_objective",
          st.kind == "global" && s.global_stage ? json_number(st.global_objective) : json(nullptr)},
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
        {"seed", o.seed},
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
     << o.seed << (r.time_limited ? " (time limit reached)" : "") << "\n";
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
      sub->add_option("--lasers", o->lasers, "Number of lasers N, 3 to 8")->default_val(4);
      sub->add_option("--objective", o->objectives,
                      "Objective term NAME[=WEIGHT] (repeatable; J = sum of weight * term): "
                      "conditioning, decoupling, noise, worst_tilt, convergence")
          ->type_name("NAME[=W]")
          ->required()
          ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
      sub->add_option(
          "--features", o->features,
          "Feature set for the layout: plane3d or points (default: the scenario's when it "
          "is one of them, else points)");
      sub->add_flag("--symmetric", o->symmetric, "Rotational symmetry of order N (4 variables)");
      sub->add_option("--radius", o->radius, "Mount radius R: origins inside this disc, m")
          ->default_val(0.15);
      sub->add_option("--mount-z", o->mount_z, "Origins on the plane z = this (camera frame), m")
          ->default_val(0.0);
      sub->add_option("--max-tilt", o->max_tilt,
                      "Directions inside the cone of this half-angle about the optical axis, deg")
          ->default_val(15.0);
      o->min_depth_option =
          sub->add_option("--min-depth", o->min_depth, "Zmin of the image constraint, m")
              ->default_str("0.7 desired_depth");
      o->max_depth_option =
          sub->add_option("--max-depth", o->max_depth, "Zmax of the image constraint, m")
              ->default_str("1.5 desired_depth");
      sub->add_option("--plane-tilt", o->plane_tilt,
                      "Plane tilts sampled by the image and separation constraints, deg")
          ->default_val(20.0);
      sub->add_option("--tilt-azimuths", o->tilt_azimuths, "Azimuths of the tilted samples")
          ->default_val(8);
      sub->add_option("--margin", o->margin, "Image margin of every spot, px")->default_val(10.0);
      sub->add_option("--separation", o->separation, "Minimum spot separation, px")
          ->default_val(20.0);
      sub->add_option("--origin-separation", o->origin_separation,
                      "Minimum distance between laser origins (housings), m; 0 = none")
          ->default_val(0.02);
      sub->add_option("--noise-px", o->noise_px, "Pixel noise sigma of the noise term, px")
          ->default_val(0.5);
      sub->add_option("--box-rotation", o->box_rotation,
                      "worst_tilt box: sensor rotation error per axis, +- deg")
          ->default_val(0.2);
      sub->add_option("--box-translation", o->box_translation,
                      "worst_tilt box: sensor translation error per axis, +- m")
          ->default_val(0.001);
      sub->add_option("--box-focal", o->box_focal, "worst_tilt box: focal scale error, +- relative")
          ->default_val(0.01);
      sub->add_option("--box-principal", o->box_principal,
                      "worst_tilt box: principal point error per axis, +- px")
          ->default_val(2.0);
      sub->add_option("--convergence-tilt", o->convergence_tilt,
                      "convergence: initial tilt, deg (default: --plane-tilt)");
      sub->add_option("--convergence-azimuths", o->convergence_azimuths,
                      "convergence: azimuths of the initial tilts (at Zmin and Zmax)")
          ->default_val(4);
      sub->add_option("--convergence-horizon", o->convergence_horizon,
                      "convergence: the pose error is measured after this many time constants "
                      "1/controller.gain (at most simulation.t_final)")
          ->default_val(3.0);
      sub->add_option("--global", o->global,
                      "Global stage: isres, direct_l, mlsl, crs, esch, none, or an NLopt name")
          ->default_val("isres");
      sub->add_option(
             "--local", o->local,
             "Local polish: cobyla, bobyqa, sbplx, neldermead, slsqp, mma, none, or an NLopt "
             "name")
          ->default_val("cobyla");
      sub->add_option("--starts", o->starts, "Global + local runs (each with its own seed)")
          ->default_val(2);
      sub->add_option("--global-evals", o->global_evals, "Evaluations per global run")
          ->default_val(1500);
      sub->add_option("--local-evals", o->local_evals, "Evaluations per local run")
          ->default_val(1000);
      sub->add_option("--max-time", o->max_time, "Time budget of the whole search, s (0 = none)")
          ->default_val(0.0);
      sub->add_flag("--no-symmetric-seed", o->no_symmetric_seed,
                    "Do not seed a general search with the best symmetric layout");
      sub->add_option("--seed", o->seed, "Seed (NLopt and the random starting points)")
          ->default_val(1);
      add_out_option(*sub, o->out, "results/optimise-<scenario name>");
      add_no_plot_flag(*sub, o->no_plot, "layout.png");
      sub->add_flag("--progress", o->progress,
                    "Progress lines on stderr even when it is not a terminal (default: only then)");
      add_quiet_flag(*sub, o->quiet);
    },
    [](OptimiseCli* o) { return run_optimise(*o); });

}  // namespace
}  // namespace slvs::cli
