// Quadratic Lyapunov candidates chosen by semidefinite programming (CSDP, solvers/sdp.hpp), the
// convex counterpart of robust_lyapunov / improve_quadratic (verify/lyapunov.hpp).
//
// Conventions. State space R^n (n >= 1), d = x - x* (x* the common equilibrium of the
// linearisations dx/dt = A_j d), V(d) = d' P d with P symmetric positive definite.
// Decay rate mu >= 0 means
//   A_j' P + P A_j + 2 mu P <= 0  (negative semidefinite) for every j,
// i.e. dV/dt <= -2 mu V along every linearisation: V(t) <= V(0) e^(-2 mu t) and the P-norm
// sqrt(V) decays like e^(-mu t). In terms of verify/lyapunov.hpp's
// decay_rate(P, A) = max_j max_d (dV/dt) / V, the LMIs say decay_rate(P, A) <= -2 mu.
//
//   max_common_decay(A): the largest mu with a common P (P >= I and the LMIs above) -- a
//   generalised eigenvalue problem, solved by bisection on mu, each step the SDP
//     minimise trace P  s.t.  P >= I,  -(A_j' P + P A_j + 2 mu P) >= 0 for every j.
//   The bracket starts at [0, min_j (-max Re eig A_j)] (no P can beat the slowest mode). The
//   reported mu is certified by the reported P through eigenvalues: mu = -decay_rate(P, A) / 2.
//   The A_j are balanced (diagonal similarity) and scaled in time before CSDP sees them.
//
//   lyapunov_shape(problem): the P whose unit level set E = {d : d' P d <= 1} has the largest
//   volume (smallest log det P) subject to
//     - decay:    A_j' P + P A_j + 2 mu P <= 0 for every j (mu given, >= 0),
//     - walls:    E inside {a_k' d <= b_k} (b_k > 0), i.e. a_k' P^-1 a_k <= b_k^2, as the LMI
//                 [[b_k^2, a_k'], [a_k, P]] >= 0 (Schur complement; linear in P),
//     - the box:  E inside |d_i| <= r_i (walls +-e_i with b = r_i), always present,
//     - excluded points: d_m' P d_m >= 1 (d_m not inside the open set d'Pd < 1; e.g. where the
//                 loop is invalid or V does not decrease).
//   log det is concave in P, so it is minimised by majorisation-minimisation: from
//   P_0 = argmin tr(diag(r)^2 P) over the constraints, P_{k+1} = argmin tr(P_k^-1 P) (the tangent
//   of log det at P_k lies above it), until log det P decreases by less than `tolerance` (the
//   volume grows by less than a factor 1 + tolerance/2) or after max_iterations steps. Each
//   accepted iterate lowers log det P (history non-increasing); the result is a stationary point
//   of the problem, not certainly its global minimum when excluded points are active (the
//   feasible set is convex in P, the objective is not).
//   The SDPs are posed in the scaled coordinates s_i = d_i / r_i (Q = D P D, D = diag(r)), so
//   that angles and metres look alike to CSDP, and every iterate is scaled up by the smallest
//   factor >= 1 that makes the walls, the box and the excluded points hold exactly (in floating
//   point); the decay LMIs, homogeneous in P, hold to CSDP's tolerance (decay_margin reports it).
//
// Feasibility of lyapunov_shape. Walls, the box and excluded points d_m != 0 can always be met
// together: scaling P up shrinks E into any neighbourhood of 0 and pushes every d_m != 0 out of
// it (tiny b_k and nearby excluded points only make P large). So the problem is infeasible
// exactly when no positive definite P satisfies the decay LMIs with that mu (mu at or above
// max_common_decay's, or no common Lyapunov function at all), or when an excluded point is the
// equilibrium itself (d_m = 0). Both are reported (feasible = false, detail), not thrown.
//
// The results are only candidates: the certification proves (or not) what they give.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include <slvs/solvers/sdp.hpp>

namespace slvs::inline verify {

struct MaxDecayOptions {
  double tolerance = 1e-7;  // stop when the bracket is narrower than tolerance * its initial top
  int max_sdps = 60;        // SDPs at most (> 0)
  solvers::SdpOptions sdp;
};

struct MaxDecayResult {
  bool feasible = false;  // a common P with mu > 0 was found
  double mu = 0.0;        // -decay_rate(P, A) / 2 of the returned P
  // Top of the final bracket: the slowest mode's rate, or the smallest mu CSDP found infeasible
  // (numerical evidence, not a proof).
  double mu_upper = 0.0;
  Eigen::MatrixXd P;  // det P = 1; empty when no common P was found
  int sdps = 0;       // SDPs solved
  std::string detail;
};

// Throws std::invalid_argument for an empty family, non-square, mismatched or non-finite A_j,
// or bad options.
MaxDecayResult max_common_decay(const std::vector<Eigen::MatrixXd>& linearisations,
                                const MaxDecayOptions& options = {});

struct HalfSpace {
  Eigen::VectorXd a;  // size n, nonzero
  double b = 1.0;     // > 0: the equilibrium is strictly inside
};

struct LyapunovShapeProblem {
  std::vector<Eigen::MatrixXd> linearisations;  // A_j, n x n; may be empty (no decay LMI)
  double mu = 0.0;                              // decay rate demanded, >= 0
  Eigen::VectorXd box_radii;                    // r_i > 0, size n (defines n)
  std::vector<HalfSpace> walls;
  std::vector<Eigen::VectorXd> excluded_points;  // d_m (relative to x*), size n
};

struct LyapunovShapeOptions {
  double tolerance = 1e-6;  // on the decrease of log det P per step, > 0
  int max_iterations = 30;  // majorisation-minimisation steps after P_0, >= 0
  solvers::SdpOptions sdp;
};

struct LyapunovShapeResult {
  bool feasible = false;
  Eigen::MatrixXd P;                    // the last accepted iterate (empty when infeasible)
  double log_det = 0.0;                 // log det P
  std::vector<double> log_det_history;  // log det of P_0, P_1, ... (accepted iterates)
  int iterations = 0;                   // accepted steps after P_0
  int sdps = 0;                         // SDPs solved (P_0's included)
  bool converged = false;               // stopped by the tolerance (not by max_iterations/CSDP)
  // -(decay_rate(P, A) + 2 mu): >= 0 when the decay LMIs hold (+inf without linearisations).
  double decay_margin = 0.0;
  std::string detail;
};

// Throws std::invalid_argument naming the field for bad input: box_radii empty, non-finite or
// <= 0; a linearisation, wall or excluded point of the wrong size or non-finite; a wall with
// a = 0 or b <= 0 (or non-finite); mu < 0 or non-finite; bad options.
LyapunovShapeResult lyapunov_shape(const LyapunovShapeProblem& problem,
                                   const LyapunovShapeOptions& options = {});

}  // namespace slvs::inline verify
