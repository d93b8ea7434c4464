// A thin, exception-safe layer over NLopt 2.7 for bound-constrained problems with nonlinear
// inequality constraints:
//
//   minimise f(x)  subject to  lower <= x <= upper,  c_i(x) <= 0  (i < m).
//
// Contract
// - One user function evaluates f and every c_i at a point (they usually share work); the layer
//   calls it once per point even though NLopt asks for the objective and the constraints
//   separately (a one-point cache keyed on the exact x).
// - Constraints go to NLopt as one vector constraint when the algorithm supports nonlinear
//   inequality constraints (supports_inequality_constraints) and ConstraintMode is kAuto or
//   kNative; otherwise (kPenalty, or kAuto with e.g. GN_DIRECT_L, LN_BOBYQA, GN_MLSL*) the layer
//   minimises the penalised objective f + penalty_weight * sum_i max(0, c_i). kNative with an
//   algorithm that cannot take them is an NloptError.
// - The best feasible point seen (max_i c_i <= feasibility_tolerance, smallest f, f finite) is
//   kept over every evaluation, whatever NLopt returns: COBYLA can report success on an infeasible
//   point, and a penalised search can end outside the feasible set. The point NLopt returns is
//   re-evaluated (the cache usually answers) and reported as `final_*`. When no feasible point was
//   seen, `x` is the least infeasible one (smallest max violation) and `feasible` is false.
// - A callback that throws makes NLopt stop (nlopt_force_stop) and minimise() throw NloptError
//   "<algorithm>: the problem function threw: <what>"; cause() holds the original exception.
//   NLopt itself never sees a C++ exception. Non-finite f or c_i count as infeasible
//   (+HUGE_VAL for NLopt) and are never kept as best.
// - Budgets: max_evaluations (calls of the user function, > 0) and max_seconds (wall clock,
//   0 = none) are enforced by the layer itself (the evaluation that reaches them is the last one;
//   NLopt is then stopped), so they also bound subsidiary optimisers (MLSL, AUGLAG). NLopt's own
//   ftol/xtol apply when set. A run stopped by the time budget is not reproducible; one stopped by
//   evaluations is, for a given seed (nlopt_srand is called with `seed` before optimising when it
//   is set).
// - Gradient-based algorithms (LD_*, GD_*) ask for gradients: the function is then called with
//   gradients = true and must fill grad (n) and jac (m x n, row-major, jac[i*n + j] = dc_i/dx_j).
//
// Not thread-safe across concurrent minimise() calls that set a seed (NLopt's generator is
// global).
#pragma once

#include <nlopt.hpp>

#include <exception>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace slvs::inline solvers {

class NloptError : public std::runtime_error {
 public:
  explicit NloptError(const std::string& message, std::exception_ptr cause = nullptr)
      : std::runtime_error(message), cause_(std::move(cause)) {}
  // The exception a callback threw, when that is why the run stopped.
  std::exception_ptr cause() const { return cause_; }

 private:
  std::exception_ptr cause_;
};

// Output of one evaluation; arrives with c sized m (and grad n, jac m*n when gradients are
// wanted), contents unspecified: fill every entry, do not resize.
struct NloptEvaluation {
  double f = 0.0;
  std::vector<double> c;
  std::vector<double> grad;
  std::vector<double> jac;
};

using NloptFunction =
    std::function<void(const std::vector<double>& x, bool gradients, NloptEvaluation& out)>;

struct NloptProblem {
  std::vector<double> lower, upper;  // size n; finite for global algorithms (G*)
  int constraints = 0;               // m
  NloptFunction function;
  double feasibility_tolerance = 1e-9;  // feasible when max_i c_i <= this (also NLopt's tol)
};

enum class ConstraintMode { kAuto, kNative, kPenalty };

struct NloptProgress {
  long evaluations = 0;
  double seconds = 0.0;
  double best_f = 0.0;  // best feasible f so far (+inf when none)
  bool have_feasible = false;
};

struct NloptOptions {
  nlopt::algorithm algorithm = nlopt::LN_COBYLA;
  // Subsidiary optimiser of the algorithms that need one (needs_local_optimizer).
  nlopt::algorithm local_algorithm = nlopt::LN_COBYLA;
  long max_evaluations = 1000;  // > 0
  double max_seconds = 0.0;     // 0 = no time limit
  double ftol_rel = 0.0;        // NLopt stopping tolerances (0 = unused)
  double xtol_rel = 0.0;
  std::vector<double> initial_step;  // empty = NLopt's default; else size n
  unsigned population = 0;           // 0 = NLopt's default (ISRES, CRS2, MLSL)
  std::optional<unsigned long> seed;
  ConstraintMode constraint_mode = ConstraintMode::kAuto;
  double penalty_weight = 1e3;
  // Called after an evaluation at most every progress_interval seconds (and never when empty).
  std::function<void(const NloptProgress&)> progress;
  double progress_interval = 1.0;
};

struct NloptResult {
  std::vector<double> x;  // best feasible point seen, or the least infeasible one
  double f = 0.0;
  std::vector<double> c;
  bool feasible = false;
  double max_violation = 0.0;  // max(0, max_i c_i) at x

  std::vector<double> final_x;  // the point NLopt returned, re-evaluated
  double final_f = 0.0;
  bool final_feasible = false;
  double final_max_violation = 0.0;

  nlopt::result code = nlopt::FAILURE;  // NLopt's return code (budget stops: MAXEVAL/MAXTIME)
  std::string code_name;                // e.g. "MAXEVAL_REACHED"
  bool constraints_native = false;      // false: penalised
  long evaluations = 0;                 // calls of the user function (the re-check included)
  double seconds = 0.0;
};

// Throws NloptError for bad input (sizes, x0 outside the bounds, no function, bad budget, an
// algorithm/constraint-mode mismatch), for NLopt's INVALID_ARGS / OUT_OF_MEMORY, and when a
// callback threw. Other NLopt failures (ROUNDOFF_LIMITED, FAILURE) are returned in `code` with
// the best point seen.
NloptResult minimise(const NloptProblem& problem, const std::vector<double>& x0,
                     const NloptOptions& options);

bool supports_inequality_constraints(nlopt::algorithm algorithm);
bool needs_local_optimizer(nlopt::algorithm algorithm);
bool uses_gradients(nlopt::algorithm algorithm);       // LD_*, GD_*
bool is_global(nlopt::algorithm algorithm);            // GN_*, GD_*, G_*
std::string algorithm_id(nlopt::algorithm algorithm);  // "LN_COBYLA"
// Accepts the names of algorithm_id(), case-insensitive.
std::optional<nlopt::algorithm> algorithm_from_id(std::string_view name);
std::string result_name(nlopt::result result);  // "SUCCESS", "MAXEVAL_REACHED", ...

}  // namespace slvs::inline solvers
