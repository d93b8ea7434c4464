// Quadratic Lyapunov candidates (docs/certify.md section 3).
//
//   solve_lyapunov(A, Q): the P of A' P + P A = -Q, by vectorisation:
//     (I (x) A' + A' (x) I) vec(P) = -vec(Q)   (Kronecker products, n^2 x n^2, full-pivot LU).
//   For A Hurwitz and Q > 0 the solution is symmetric positive definite and
//   V = (x - x*)' P (x - x*) decreases along the linearisation dx/dt = A (x - x*).
//
//   improve_quadratic(...): a P that enlarges the estimated certified set, by NLopt (derivative
//   free, seeded) over P = L L' (L lower triangular, det P = 1): it maximises the volume
//   c(P)^(n/2) / sqrt(det P) of {V <= c(P)}, c(P) the smallest V over the samples that are
//   invalid or where dV/dt >= 0 (f sampled once: f does not depend on P), subject to
//   decay_rate(P, A_k) <= rate_bound for the linearisations A_k given (e.g. at the corners of the
//   parameter box).
//   The result is only a candidate: the certification proves (or not) what it gives.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace slvs::inline verify {

// Throws std::invalid_argument when A is not Hurwitz or the solution is not positive definite.
Eigen::MatrixXd solve_lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);

// Worst decay rate of V = x' P x along the linearisations dx/dt = A_k x:
//   max_k lambda_max(L^-1 (P A_k + A_k' P) L^-T),  P = L L'
// (= max_k max_x (dV/dt) / V; < 0 iff V is a common Lyapunov function of every A_k). Scale-free.
double decay_rate(const Eigen::MatrixXd& P, const std::vector<Eigen::MatrixXd>& linearisations);

// A P that minimises decay_rate over the A_k (a common Lyapunov function for a family of
// linearisations, e.g. over a parameter box): NLopt (LN_SBPLX, seeded) over the Cholesky factor,
// from P0. Returned with the determinant of P0.
Eigen::MatrixXd robust_lyapunov(const Eigen::MatrixXd& P0,
                                const std::vector<Eigen::MatrixXd>& linearisations,
                                long evaluations = 4000, unsigned seed = 1);

struct LyapunovSample {
  Eigen::VectorXd x;  // state
  Eigen::VectorXd f;  // dx/dt there (for some parameter)
  bool valid = true;
};

struct ImproveOptions {
  long max_evaluations = 3000;
  unsigned seed = 1;
  double floor = 1e-6;        // samples with V below floor * (largest V) are ignored
  double rate_bound = -0.05;  // the improved P keeps decay_rate <= this
};

struct ImproveResult {
  Eigen::MatrixXd P;          // scaled like the initial P (same determinant)
  double volume_gain = 1;     // estimated volume ratio over the initial P
  double level_estimate = 0;  // c(P) on the samples
};

ImproveResult improve_quadratic(const Eigen::MatrixXd& P0, const Eigen::VectorXd& center,
                                const std::vector<LyapunovSample>& samples,
                                const std::vector<Eigen::MatrixXd>& linearisations,
                                const ImproveOptions& options = {});

// Level c(P) of the samples (see above); +inf when no sample bounds it.
double sampled_level(const Eigen::MatrixXd& P, const Eigen::VectorXd& center,
                     const std::vector<LyapunovSample>& samples, double floor);

}  // namespace slvs::inline verify
