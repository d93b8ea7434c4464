// Laser layout design: where to put N lasers (3 to 8) on the emitter mount, and where to point
// them, so that the servo loop on a plane is well conditioned, decoupled, insensitive to pixel
// noise and to calibration errors, and converges. docs/layout.md states every formula; this
// header states the contract.
//
// Design variables (camera frame), all in [-1, 1] (normalised):
//   laser k: origin O_k = (R a_k, R b_k, z_mount) with (a_k, b_k) in the unit disc (constraint),
//            direction u_k = (sin(t) w_k / t, cos(t)), w_k = theta_max (c_k, d_k),
//            t = |w_k| <= theta_max (constraint) (the two angles: tilt t from the optical axis
//            towards azimuth atan2(d_k, c_k)).
//   general: 4N variables; symmetric: the 4 of laser 0, laser k being laser 0 rotated by
//            2 pi k / N about the optical axis (rotational symmetry of order N).
// Feature set: plane3d or points (the only sets that accept any layout); the cross-only sets
// (decoupled, points_combination, area_angles, robust) are refused.
//
// Objective terms (all minimised; evaluated with the model code at the desired pose, the plane
// Z = Z* facing the camera, unless said otherwise):
//   conditioning  1 - sigma_3 / sigma_1 of L* on the controlled DOF (the controller's L*)
//   decoupling    sum_{i != j} C_ij^2 / sum_ij C_ij^2, C = Ln' Ln, Ln = L* with unit columns
//   noise         1000 sqrt(var alpha + var beta + var gamma / Z*^2), the plane covariance
//                 L_abg L*^+ Sigma_s L*^+' L_abg' from pixel noise sigma (px, each coordinate)
//   worst_tilt    max |final tilt| (deg) at the equilibria (find_equilibrium, planar Newton
//                 from the desired pose) over samples of an error box centred on the scenario's
//                 [errors], s* from the model: the 2m one-at-a-time extremes of the m box axes,
//                 the corner that the linear model built from them predicts worst, then up to
//                 two rounds of single-sign flips from that corner (a vertex climb; 2m + 1 + up
//                 to 2m equilibria)
//   convergence   mean over initial poses (tilt convergence_tilt_deg at convergence_azimuths
//                 azimuths, depths Zmin and Zmax) of the pose error left after the horizon
//                 T = min(t_final, convergence_time_constants / gain), relative to the initial
//                 one: (|tilt_T| / tilt_0 + |depth_T - Z*| / |Z_0 - Z*|) / 2 (at most 2; 2 for a
//                 run that loses a spot or fails); simulate() on the planar plant,
//                 record_samples = false, with the scenario's errors, s* and controller. Pose
//                 space, not feature space: a feature-space tolerance would favour layouts whose
//                 features barely move.
// J = sum_i weight_i term_i. Non-finite terms are replaced by caps (1, 1, 1e4, 90, 2). During
// a search (evaluate without all_terms), worst_tilt and convergence take their caps without being
// computed when the largest scaled constraint exceeds 1 (a spot 100 px outside the image, or
// not formed): far from feasibility they cost much and decide nothing.
//
// Constraints (c <= 0, scaled to order 1), checked with the nominal camera and sensor on a finite
// set of planes: depths {Zmin, Z*, Zmax} x (tilt 0 and tilt `plane_tilt_deg` at `tilt_azimuths`
// azimuths), plus the plane seen from the scenario's initial pose; see samples():
//   image        per laser: (margin - smallest distance of its spot to the image border) / 100 px
//   separation   per pair: (min_separation - smallest pixel distance of the two spots) / 100 px
//   mount        per laser: |(a_k, b_k)|^2 - 1 (origin inside the disc of radius R)
//   cone         per laser: (t_k / theta_max)^2 - 1
//   origins      per pair (when min_origin_separation > 0): (d0 - |O_i - O_j|) / R
// A spot that is not formed (ray misses, behind the camera, grazing) counts 10 in its image and
// separation constraints; mount and cone are one constraint each (the max over the lasers) in the
// symmetric parametrisation.
//
// Search (optimise_layout): per start a global NLopt stage from a random point, then a local
// polish; plus polishes of the regular N-gon and (general problems) of the best symmetric layout.
// Constraints go to NLopt natively when the algorithm takes them, else as a penalty
// J + 100 sum max(0, c_i) (solvers/nlopt_problem.hpp); the best feasible point seen is kept and
// re-checked after a round trip through the scenario TOML. Deterministic for a given seed when
// no time limit stops it.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <slvs/model/enum_names.hpp>
#include <slvs/servo/servo_system.hpp>
#include <slvs/solvers/nlopt_problem.hpp>

namespace slvs::inline analysis {

class LayoutError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class LayoutObjective { kConditioning, kDecoupling, kNoise, kWorstTilt, kConvergence };
inline constexpr int kLayoutObjectiveCount = 5;
constexpr auto names_of(LayoutObjective) {
  return names_in_order<LayoutObjective>(
      {"conditioning", "decoupling", "noise", "worst_tilt", "convergence"});
}

struct WeightedObjective {
  LayoutObjective objective = LayoutObjective::kConditioning;
  double weight = 1.0;  // > 0
};

struct LayoutProblem {
  // Camera, surface (a plane), task (desired depth Z*, initial pose, s* source), controller,
  // errors and simulation settings. The sensor and task.features are replaced.
  Scenario scenario;
  FeatureSetKind features = FeatureSetKind::kPoints;  // plane3d or points
  std::vector<WeightedObjective> objectives;          // at least one, each name once

  // Design space.
  int lasers = 4;              // N, 3..8
  double mount_radius = 0.15;  // R, m
  double mount_z = 0.0;        // origins on the plane z = mount_z (camera frame), m
  double max_tilt_deg = 15.0;  // theta_max, in (0, 60]
  bool symmetric = false;      // rotational symmetry of order N

  // Constraints.
  double min_depth = 0.42;              // Zmin, m (> 0)
  double max_depth = 0.9;               // Zmax, m (>= Zmin)
  double plane_tilt_deg = 20.0;         // plane tilts sampled up to this, deg, [0, 60]
  int tilt_azimuths = 8;                // azimuths of the tilted samples, >= 1
  double image_margin_px = 10.0;        // >= 0
  double min_separation_px = 20.0;      // >= 0
  double min_origin_separation = 0.02;  // m, >= 0 (0: no constraint)

  // Objective settings.
  double noise_px = 0.5;                    // sigma, px (> 0)
  double box_rotation_deg = 0.2;            // sensor_rotation_deg[i] +- this
  double box_translation = 0.001;           // sensor_translation[i] +- this, m
  double box_focal = 0.01;                  // fx_scale = fy_scale = 1 +- this (relative)
  double box_principal_px = 2.0;            // u0_offset, v0_offset +- this, px
  double convergence_tilt_deg = 20.0;       // initial poses: this tilt at convergence_azimuths
  int convergence_azimuths = 4;             // azimuths, at depths Zmin and Zmax (2 x this poses)
  double convergence_time_constants = 3.0;  // horizon T = this / controller.gain (<= t_final)
};

// One plane of the constraint sample set, in the camera frame (Z = alpha X + beta Y + gamma).
struct LayoutSample {
  PlaneDepth<double> plane;
  std::string label;  // e.g. "Z=0.42 tilt=20 az=45", "desired", "initial pose"
};

struct LayoutSpots {
  std::string label;
  std::vector<std::optional<Eigen::Vector2d>> pixels;  // nullopt: spot not formed
};

// Terms and details of one layout.
struct LayoutEvaluation {
  std::array<double, kLayoutObjectiveCount> terms;  // NaN when not computed
  double objective = 0.0;                           // sum of weight * term (computed terms)

  // Details.
  double conditioning = 0.0;  // sigma_3 / sigma_1 (the term is 1 minus this)
  std::vector<double> singular_values;
  double noise_tilt_std_deg = 0.0, noise_depth_std_mm = 0.0;
  double worst_tilt_deg = 0.0;
  std::string worst_tilt_sample;  // e.g. "sensor_rotation_deg[1]+", "predicted corner"
  int tilt_samples = 0, tilt_failures = 0;
  int convergence_runs = 0;
  int converged_runs = 0;               // runs that kept every spot until T (or converged)
  double convergence_horizon = 0.0;     // T, s
  double mean_residual_tilt_deg = 0.0;  // at T, over those runs
  double mean_residual_depth_mm = 0.0;

  // Constraints.
  std::vector<double> constraints;  // c <= 0 (the NLopt vector)
  double max_violation = 0.0;
  bool feasible = false;
  double image_margin_px = 0.0;    // smallest spot distance to the border (-inf: not formed)
  double min_separation_px = 0.0;  // smallest pixel distance between two spots
  double max_origin_radius = 0.0;  // m
  double max_direction_tilt_deg = 0.0;
  double min_origin_distance = 0.0;  // m
  std::vector<LayoutSpots> spots;    // nominal pixels on every sample plane (when asked)
};

// A layout is feasible when every scaled constraint's violation is at most this (the evaluator's
// verdict and the search's NLopt tolerance).
inline constexpr double kLayoutFeasibilityTolerance = 1e-9;

// A number in messages and progress lines (ostream's default format, e.g. "0.001", "1.5e+06").
std::string layout_number_text(double v);

class LayoutEvaluator {
 public:
  // Validates the problem (throws LayoutError with a one-line message naming the setting).
  explicit LayoutEvaluator(LayoutProblem problem);

  const LayoutProblem& problem() const { return problem_; }
  int dimension() const;         // 4N or 4
  int constraint_count() const;  // size of the NLopt constraint vector
  const std::vector<LayoutSample>& samples() const { return samples_; }
  const Pose<double>& desired_pose() const { return desired_pose_; }

  // Design vector -> sensor (unit directions) and back (sensor -> nearest design vector, for
  // starting points; the reference layouts are encoded exactly).
  LaserSensor<double> decode(const std::vector<double>& z) const;
  std::vector<double> encode(const LaserSensor<double>& sensor) const;

  // Evaluates a sensor of any size >= 3 (constraints on its own lasers). `all_terms`: every
  // term, else only the weighted ones. `spots`: fill LayoutEvaluation::spots.
  LayoutEvaluation evaluate(const LaserSensor<double>& sensor, bool all_terms = false,
                            bool spots = false) const;

  // The scenario of a layout: the problem's scenario with sensor.layout = "explicit" and these
  // lasers, task.features = the problem's set, errors.laser dropped when its size differs.
  Scenario scenario_with(const LaserSensor<double>& sensor) const;
  // The sensor of such a scenario (explicit layout).
  static LaserSensor<double> sensor_of(const Scenario& scenario);

  // The nominal cross (4 lasers, the scenario's sensor.half_width) and the regular N-gon of
  // parallel lasers at that radius, first laser on +x (the cross for N = 4).
  LaserSensor<double> nominal_cross() const;
  LaserSensor<double> regular_polygon() const;

 private:
  LayoutProblem problem_;
  Pose<double> desired_pose_;
  Scenario base_;  // explicit desired pose, initial pose = desired pose
  std::vector<LayoutSample> samples_;
  PinholeCamera<double> camera_;
  std::array<double, kLayoutObjectiveCount> weights_{};
};

struct LayoutSearchOptions {
  bool global_stage = true;
  nlopt::algorithm global_algorithm = nlopt::GN_ISRES;
  bool local_stage = true;
  nlopt::algorithm local_algorithm = nlopt::LN_COBYLA;
  int starts = 4;                // global + local runs, each with its own seed
  bool polish_reference = true;  // also a local run from the regular N-gon (the cross for N=4)
  // General (non-symmetric) problems: first solve the symmetric problem (same budgets, same
  // starts), then add a local run from its best layout. The general result is then at least as
  // good as the best symmetric layout found.
  bool symmetric_seed = true;
  long global_evaluations = 1500;  // per start
  long local_evaluations = 400;    // per start
  double max_seconds = 0.0;        // whole search, 0 = none
  unsigned long seed = 1;
  std::function<void(const std::string&)> progress;  // one-line messages (about once a second)
};

// A start of the search: a polish of the regular N-gon (reference), of the symmetric stage's best
// (symmetric), or a global run and its polish (global).
enum class LayoutStartKind { kReference, kSymmetric, kGlobal };
constexpr auto names_of(LayoutStartKind) {
  return names_in_order<LayoutStartKind>({"reference", "symmetric", "global"});
}

struct LayoutStartReport {
  LayoutStartKind kind = LayoutStartKind::kGlobal;
  unsigned long nlopt_seed = 0;
  double global_objective = 0.0;
  bool global_feasible = false;
  std::string global_code;
  double objective = 0.0;  // after the local stage
  bool feasible = false;
  std::string local_code;
  long evaluations = 0;
  double seconds = 0.0;
};

struct LayoutResult {
  LaserSensor<double> sensor;   // best feasible layout, as read back from its scenario TOML
  std::string scenario_toml;    // scenario_to_toml(scenario_with(best)); `sensor` is parsed from it
  LayoutEvaluation evaluation;  // all terms, spots
  std::vector<LayoutStartReport> starts;
  long evaluations = 0;
  double seconds = 0.0;
  double seconds_to_best = 0.0;  // when the best layout was first reached
  bool time_limited = false;
  std::string constraint_handling;  // "native" or "penalty" (of the global stage)
  // General problems with symmetric_seed: the symmetric stage's result (objective, evaluations,
  // seconds; evaluations and seconds are included in the totals above).
  std::optional<double> symmetric_objective;
  long symmetric_evaluations = 0;
  double symmetric_seconds = 0.0;
};

// Multi-start global + local search. Throws LayoutError when no feasible layout was found
// (message: the least violated constraint group), solvers::NloptError on solver failures.
LayoutResult optimise_layout(const LayoutEvaluator& evaluator, const LayoutSearchOptions& options);

}  // namespace slvs::inline analysis
