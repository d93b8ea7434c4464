// A thin, safe layer over CSDP 6.2 (Debian libsdp-dev) for semidefinite programs in LMI form:
//
//   minimise c' y  subject to  F_b(y) = F0_b + sum_i y_i F_{i,b} >= 0  for every block b
//
// (">= 0": positive semidefinite; y in R^m, m = c.size(); F0_b and every F_{i,b} symmetric and of
// the same size n_b x n_b).
//
// Mapping to CSDP. CSDP solves the pair
//   (P)  max tr(C X)  s.t.  tr(A_i X) = a_i (i = 1..m),  X >= 0
//   (D)  min a' y     s.t.  sum_i y_i A_i - C = Z >= 0
// and the LMI is its dual (D) with A_i = F_i (no sign change), C = -F0, a = c: then
// Z = F0 + sum_i y_i F_i = F(y). (P) is the LMI's Lagrange dual: max -tr(F0 X) s.t.
// tr(F_i X) = c_i, X >= 0, whose value bounds c' y from below.
//
// Status, in CSDP's own convention (its return codes):
//   0 kSolved           every tolerance met.
//   1 kPrimalInfeasible CSDP's (P) is infeasible: y is a certificate with c' y = -1 and
//                       sum_i y_i F_i >= 0, a direction along which c' y decreases without bound.
//                       For the LMI: unbounded below (if it is feasible at all).
//   2 kDualInfeasible   CSDP's (D), that is the LMI itself, is infeasible: no y gives F(y) >= 0.
//   3 kPartialSuccess   solved to reduced accuracy (within 1000 times the tolerances).
//   4..10 kFailed       iteration limit, stuck at the edge of feasibility, lack of progress,
//                       singular X/Z/O, NaN/Inf, stopped by a signal; y is CSDP's best iterate.
// csdp_code and detail keep the exact code and its meaning.
//
// Contract
// - Input is validated before CSDP is called: sizes, symmetry (exact, F == F'; M + M' is exactly
//   symmetric), finite entries, every variable appearing in some block, m >= 1; violations throw
//   std::invalid_argument naming the block and variable ("solve_lmi: block 2, F[0] is not
//   symmetric").
// - Blocks whose matrices are all diagonal (1x1 blocks in particular) go to CSDP as one diagonal
//   (LP) block; the others as dense blocks.
// - CSDP prints nothing (printlevel 0) and never reads a param.csdp file: the parameters are
//   CSDP's documented defaults (initparams.c) with axtol = atytol = objtol = tolerance and
//   maxiter = max_iterations. easy_sdp() and initparams() are not called.
// - Everything CSDP allocates is freed on every path (RAII); the problem data the layer builds
//   live in C++ containers.
// - CSDP keeps global state (a static work array in op_o, timing globals in sdp.c): calls into
//   CSDP are serialised by a process-wide mutex, so solve_lmi is safe to call from several
//   threads but the solves do not run concurrently.
// - CSDP calls exit(205) when malloc fails; that cannot be caught.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace slvs::inline solvers {

struct LmiBlock {
  Eigen::MatrixXd F0;
  std::vector<Eigen::MatrixXd> F;  // F.size() == number of variables
};

struct LmiProblem {
  Eigen::VectorXd c;
  std::vector<LmiBlock> blocks;
};

struct SdpOptions {
  double tolerance = 1e-8;   // CSDP's axtol, atytol and objtol (relative), > 0
  int max_iterations = 100;  // CSDP's maxiter, > 0
};

enum class SdpStatus { kSolved, kPrimalInfeasible, kDualInfeasible, kPartialSuccess, kFailed };

struct SdpResult {
  SdpStatus status = SdpStatus::kFailed;
  int csdp_code = -1;      // CSDP's return code, 0..10
  Eigen::VectorXd y;       // the solution (or certificate / best iterate, see above)
  double objective = 0.0;  // c' y
  double bound = 0.0;      // CSDP's primal objective -tr(F0 X): c' y >= bound at the optimum
  // Smallest eigenvalue of F_b(y) over the blocks (>= about -tolerance * scale when solved).
  double min_eigenvalue = 0.0;
  std::string detail;  // "CSDP 0: solved", "CSDP 4: maximum iterations reached", ...
};

SdpResult solve_lmi(const LmiProblem& problem, const SdpOptions& options = {});

const char* to_string(SdpStatus status);  // "solved", "primal infeasible", ...

}  // namespace slvs::inline solvers
