// Local stability of a servo loop at an equilibrium (analysis/equilibrium.hpp).
//
// Closed-loop Jacobian:
//   planar surface, laser features: J = d(dx/dt)/dx of the reduced planar model at the root,
//     x = (alpha, beta, gamma), by forward-mode autodiff through the model code (analytic),
//     checked against central finite differences (jacobian_check_error);
//   otherwise: the full pose, local coordinates xi (pose = pose* exp(xi)), J = d v_applied / d xi
//     (dxi/dt = v_applied to first order) by central finite differences, restricted to the
//     controlled DOF (the other rows are zero, so their eigenvalues are 0: neutral directions).
// Verdict: "stable" when every eigenvalue of J (controlled part) has real part below
// -margin * scale, "unstable" when one is above +margin * scale, "marginal" otherwise
// (scale = largest |eigenvalue|, or 1).
// Also reported: the eigenvalues of L_hat^+ L_cmd on the controlled DOF, L_cmd = L blockdiag(R_he,
// R_he) the true interaction matrix w.r.t. the commanded screw. At a root where e = 0 the
// linearisation is exactly -lambda L_hat^+ L_cmd, so its smallest real part must be > 0.
#pragma once

#include <slvs/model/enum_names.hpp>

#include <complex>
#include <string>
#include <vector>

#include <slvs/analysis/equilibrium.hpp>

namespace slvs::inline analysis {

struct StabilityOptions {
  double margin = 1e-9;
  double fd_step = 1e-6;
};

// The local stability verdict (names as in sweep.csv): stable, unstable, marginal (the largest
// real part within the margin of 0), no_equilibrium.
enum class StabilityVerdict { kStable, kUnstable, kMarginal, kNoEquilibrium };
// The closed loop whose Jacobian is taken: the planar loop (autodiff) or the full pose (finite
// differences).
enum class StabilityModel { kPlanar, kFullPose };
constexpr auto names_of(StabilityModel) {
  return names_in_order<StabilityModel>({"planar", "full_pose"});
}

constexpr auto names_of(StabilityVerdict) {
  return names_in_order<StabilityVerdict>({"stable", "unstable", "marginal", "no_equilibrium"});
}

struct StabilityResult {
  StabilityVerdict verdict = StabilityVerdict::kNoEquilibrium;
  StabilityModel model = StabilityModel::kPlanar;
  Eigen::MatrixXd jacobian;
  std::vector<std::complex<double>> eigenvalues;  // of J, sorted by real part (descending)
  double max_real_part = 0.0;
  double jacobian_check_error = 0.0;                          // planar: max |J_autodiff - J_fd|
  std::vector<std::complex<double>> interaction_eigenvalues;  // of L_hat^+ L_cmd
  double min_interaction_real_part = 0.0;
};

StabilityResult local_stability(const ServoSystem& system, const EquilibriumResult& equilibrium,
                                const StabilityOptions& options = {});

}  // namespace slvs::inline analysis
