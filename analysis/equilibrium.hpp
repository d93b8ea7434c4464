// Equilibria of a servo loop under truth errors.
//
// An equilibrium is a configuration where the commanded screw vanishes on the controlled DOF:
// L_hat^+ (s - s*) = 0. Two kinds are told apart:
//   "converged": e = s - s* itself vanishes there (the task function cancels);
//   "stalled":   e != 0 but L_hat^+ e = 0 (a local minimum of the task, not its goal).
//
// Planar surface, laser features: Newton's method on the reduced planar model
// x = (alpha, beta, gamma) (the true plane in the camera frame; docs/math.md section 8), with the
// analytic Jacobian d(dx/dt)/dx obtained by forward-mode autodiff through the model code.
// With the plane DOF, L_abg restricted to (Vz, Wx, Wy) has determinant -(1 + alpha^2 + beta^2),
// so dx/dt = 0 exactly when the commanded screw vanishes. The root is then checked on the
// full-pose model at a camera pose that sees that plane.
// Other surfaces (and object points): Newton on the controlled DOF of the full pose,
// pose = start * exp(xi) with xi on the controlled DOF, finite-difference Jacobian.
// Newton starts from the end of a simulation from the scenario's initial pose (so the
// equilibrium found is the one the loop actually approaches, when it approaches one) and, failing
// that, from the desired pose.
#pragma once

#include <slvs/model/enum_names.hpp>

#include <string>

#include <slvs/servo/servo_system.hpp>
#include <slvs/servo/simulate.hpp>

namespace slvs::inline analysis {

struct EquilibriumOptions {
  double tolerance = 1e-11;  // on |commanded screw|, and Newton step size
  int max_iterations = 60;
  double cancel_tolerance = 1e-7;  // |e| below this counts as the task function cancelling
  bool start_from_simulation = true;
};

// What an equilibrium is (names as in sweep.csv): converged (the task function cancels there,
// |e| < cancel_tolerance), stalled (the screw vanishes with |e| > 0), not_found.
enum class EquilibriumKind { kConverged, kStalled, kNotFound };
// How the root was searched: Newton on the planar loop's plane (alpha, beta, gamma) or on the
// camera pose.
enum class EquilibriumMethod { kPlanarNewton, kPoseNewton };
constexpr auto names_of(EquilibriumMethod) {
  return names_in_order<EquilibriumMethod>({"planar_newton", "pose_newton"});
}

constexpr auto names_of(EquilibriumKind) {
  return names_in_order<EquilibriumKind>({"converged", "stalled", "not_found"});
}

struct EquilibriumResult {
  bool found = false;
  EquilibriumKind kind = EquilibriumKind::kNotFound;
  EquilibriumMethod method = EquilibriumMethod::kPlanarNewton;
  std::string detail;                 // why not found
  Pose<double> pose;                  // a camera pose at the equilibrium (world-from-camera)
  PlaneDepth<double> plane;           // the true plane in the camera frame (planar surfaces)
  double screw_norm = 0.0;            // |commanded screw| at the root
  double error_norm = 0.0;            // |e| at the root
  double tilt_deg = 0.0;              // optical axis vs surface normal where the axis meets it
  double depth = 0.0;                 // along the optical axis
  double tilt_error_deg = 0.0;        // tilt minus the desired tilt (0: facing the surface)
  double depth_error = 0.0;           // depth minus task.desired_depth
  double full_pose_screw_norm = 0.0;  // planar roots: |commanded screw| on the full-pose model
  int iterations = 0;
};

EquilibriumResult find_equilibrium(const ServoSystem& system,
                                   const EquilibriumOptions& options = {});

// The same, with the full-pose simulation from the initial pose already run (its summary):
// Newton starts from its end pose when options.start_from_simulation (a sweep simulates each
// point anyway, so the loop is not simulated twice).
EquilibriumResult find_equilibrium(const ServoSystem& system, const SimulationSummary& simulated,
                                   const EquilibriumOptions& options = {});

// A camera pose that sees the world plane of `system` as `plane` in its own frame (the
// rotation closest to the desired pose's that does so).
Pose<double> pose_seeing_plane(const ServoSystem& system, const PlaneDepth<double>& plane);

}  // namespace slvs::inline analysis
