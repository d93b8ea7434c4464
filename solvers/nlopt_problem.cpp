#include <slvs/solvers/nlopt_problem.hpp>

#include <nlopt.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

namespace slvs::inline solvers {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct OptDeleter {
  void operator()(nlopt_opt o) const { nlopt_destroy(o); }
};
using OptHandle = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

double max_violation_of(const std::vector<double>& c) {
  double v = 0.0;
  for (const double ci : c) v = std::max(v, ci);
  return v;
}

// Everything the trampolines need; NLopt only sees a pointer to it.
struct Context {
  const NloptProblem* problem = nullptr;
  const NloptOptions* options = nullptr;
  nlopt_opt opt = nullptr;
  int n = 0, m = 0;
  bool penalised = false;
  Clock::time_point start;
  Clock::time_point last_progress;

  // One-point cache.
  bool cache_valid = false, cache_gradients = false;
  std::vector<double> cache_x;
  NloptEvaluation cache;
  NloptEvaluation dead;  // returned once the run is being stopped
  double cache_violation = 0.0;

  // Best feasible and least infeasible points seen.
  bool have_feasible = false, have_any = false;
  std::vector<double> best_x, least_x;
  NloptEvaluation best, least;
  double least_violation = kInf;

  long evaluations = 0;
  nlopt_result budget_stop = NLOPT_SUCCESS;  // MAXEVAL / MAXTIME once the layer stopped NLopt
  std::exception_ptr error;
  std::string error_message;
  std::vector<double> xbuf;

  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start).count(); }

  void stop_with(std::exception_ptr e, std::string message) {
    if (!error) {
      error = std::move(e);
      error_message = std::move(message);
    }
    nlopt_force_stop(opt);
  }

  void record(const std::vector<double>& x, const NloptEvaluation& e, double violation) {
    const bool feasible = std::isfinite(e.f) && violation <= problem->feasibility_tolerance;
    if (feasible && (!have_feasible || e.f < best.f)) {
      have_feasible = true;
      best_x = x;
      best = e;
    }
    if (!have_any || violation < least_violation ||
        (violation == least_violation && e.f < least.f)) {
      have_any = true;
      least_x = x;
      least = e;
      least_violation = violation;
    }
  }

  // Evaluates at x through the cache. With `bounded`, refuses to call the user function once a
  // callback failed or a budget stopped the run (returns +HUGE_VAL values instead).
  const NloptEvaluation& evaluate(const std::vector<double>& x, bool gradients, bool bounded) {
    if (cache_valid && x == cache_x && (!gradients || cache_gradients)) return cache;
    if (bounded && (error || budget_stop != NLOPT_SUCCESS)) {
      dead.f = HUGE_VAL;
      dead.c.assign(std::size_t(m), HUGE_VAL);
      dead.grad.assign(gradients ? std::size_t(n) : 0u, 0.0);
      dead.jac.assign(gradients ? std::size_t(m) * std::size_t(n) : 0u, 0.0);
      return dead;
    }
    cache_valid = false;
    cache.c.assign(std::size_t(m), 0.0);
    cache.grad.assign(gradients ? std::size_t(n) : 0u, 0.0);
    cache.jac.assign(gradients ? std::size_t(m) * std::size_t(n) : 0u, 0.0);
    try {
      problem->function(x, gradients, cache);
    } catch (...) {
      std::string what = "unknown exception";
      try {
        throw;
      } catch (const std::exception& ex) {
        what = ex.what();
      } catch (...) {
      }
      stop_with(std::current_exception(), what);
      cache.f = HUGE_VAL;
      cache.c.assign(std::size_t(m), HUGE_VAL);
      return cache;
    }
    ++evaluations;
    if (cache.c.size() != std::size_t(m) ||
        (gradients && (cache.grad.size() != std::size_t(n) ||
                       cache.jac.size() != std::size_t(m) * std::size_t(n)))) {
      stop_with(std::make_exception_ptr(NloptError("the problem function resized its outputs")),
                "the problem function resized its outputs");
      cache.f = HUGE_VAL;
      return cache;
    }
    if (!std::isfinite(cache.f)) cache.f = HUGE_VAL;
    for (double& ci : cache.c)
      if (!std::isfinite(ci)) ci = HUGE_VAL;
    cache_violation = max_violation_of(cache.c);
    cache_x = x;
    cache_valid = true;
    cache_gradients = gradients;
    record(x, cache, cache_violation);

    if (bounded) {
      if (evaluations >= options->max_evaluations) {
        budget_stop = NLOPT_MAXEVAL_REACHED;
        nlopt_force_stop(opt);
      } else if (options->max_seconds > 0 && elapsed() >= options->max_seconds) {
        budget_stop = NLOPT_MAXTIME_REACHED;
        nlopt_force_stop(opt);
      }
      if (options->progress) {
        const auto now = Clock::now();
        if (std::chrono::duration<double>(now - last_progress).count() >=
            options->progress_interval) {
          last_progress = now;
          NloptProgress p;
          p.evaluations = evaluations;
          p.seconds = elapsed();
          p.have_feasible = have_feasible;
          p.best_f = have_feasible ? best.f : kInf;
          try {
            options->progress(p);
          } catch (const std::exception& ex) {
            stop_with(std::current_exception(), ex.what());
          } catch (...) {
            stop_with(std::current_exception(), "unknown exception");
          }
        }
      }
    }
    return cache;
  }

  double penalised_value(const NloptEvaluation& e) const {
    if (!penalised) return e.f;
    if (!(e.f < HUGE_VAL)) return HUGE_VAL;
    double p = 0.0;
    for (const double ci : e.c) {
      if (!(ci < HUGE_VAL)) return HUGE_VAL;
      p += std::max(0.0, ci);
    }
    return e.f + options->penalty_weight * p;
  }
};

double objective_trampoline(unsigned n, const double* x, double* grad, void* data) {
  auto* ctx = static_cast<Context*>(data);
  try {
    ctx->xbuf.assign(x, x + n);
    const NloptEvaluation& e = ctx->evaluate(ctx->xbuf, grad != nullptr, true);
    if (grad) {
      for (unsigned j = 0; j < n; ++j) grad[j] = e.grad.empty() ? 0.0 : e.grad[j];
      if (ctx->penalised && !e.jac.empty()) {
        for (int i = 0; i < ctx->m; ++i)
          if (e.c[std::size_t(i)] > 0)
            for (unsigned j = 0; j < n; ++j)
              grad[j] += ctx->options->penalty_weight * e.jac[std::size_t(i) * n + j];
      }
    }
    return ctx->penalised_value(e);
  } catch (...) {
    ctx->stop_with(std::current_exception(), "exception in the objective trampoline");
    return HUGE_VAL;
  }
}

void constraint_trampoline(unsigned m, double* result, unsigned n, const double* x, double* grad,
                           void* data) {
  auto* ctx = static_cast<Context*>(data);
  try {
    ctx->xbuf.assign(x, x + n);
    const NloptEvaluation& e = ctx->evaluate(ctx->xbuf, grad != nullptr, true);
    for (unsigned i = 0; i < m; ++i) result[i] = e.c[i];
    if (grad)
      for (std::size_t k = 0; k < std::size_t(m) * n; ++k) grad[k] = e.jac.empty() ? 0.0 : e.jac[k];
  } catch (...) {
    ctx->stop_with(std::current_exception(), "exception in the constraint trampoline");
    for (unsigned i = 0; i < m; ++i) result[i] = HUGE_VAL;
  }
}

void check(nlopt_result r, nlopt_opt o, const std::string& what) {
  if (r < 0) {
    const char* msg = o ? nlopt_get_errmsg(o) : nullptr;
    throw NloptError(what + " failed" + (msg ? std::string(": ") + msg : std::string()));
  }
}

// The augmented Lagrangian wrappers: they take constraints and need a subsidiary optimiser.
constexpr nlopt::algorithm kAugmentedLagrangian[] = {nlopt::AUGLAG,       nlopt::AUGLAG_EQ,
                                                     nlopt::LN_AUGLAG,    nlopt::LD_AUGLAG,
                                                     nlopt::LN_AUGLAG_EQ, nlopt::LD_AUGLAG_EQ};
// The algorithms that take inequality constraints themselves.
constexpr nlopt::algorithm kWithInequalities[] = {
    nlopt::LN_COBYLA, nlopt::LD_MMA, nlopt::LD_CCSAQ,       nlopt::LD_SLSQP,
    nlopt::GN_ISRES,  nlopt::GN_AGS, nlopt::GN_ORIG_DIRECT, nlopt::GN_ORIG_DIRECT_L};
// Multi-level single linkage: a global search made of local runs.
constexpr nlopt::algorithm kMultiLevel[] = {nlopt::G_MLSL,  nlopt::G_MLSL_LDS,  nlopt::GN_MLSL,
                                            nlopt::GD_MLSL, nlopt::GN_MLSL_LDS, nlopt::GD_MLSL_LDS};

template <std::size_t N>
bool listed(const nlopt::algorithm (&list)[N], nlopt::algorithm a) {
  return std::find(std::begin(list), std::end(list), a) != std::end(list);
}

}  // namespace

bool supports_inequality_constraints(nlopt::algorithm a) {
  return listed(kWithInequalities, a) || listed(kAugmentedLagrangian, a);
}

bool needs_local_optimizer(nlopt::algorithm a) {
  return listed(kMultiLevel, a) || listed(kAugmentedLagrangian, a);
}

std::string algorithm_id(nlopt::algorithm a) {
  const char* s = nlopt_algorithm_to_string(nlopt_algorithm(a));
  return s ? std::string(s) : std::string("UNKNOWN");
}

bool uses_gradients(nlopt::algorithm a) {
  const std::string name = algorithm_id(a);
  return name.rfind("LD_", 0) == 0 || name.rfind("GD_", 0) == 0;
}

bool is_global(nlopt::algorithm a) {
  return algorithm_id(a).rfind("G", 0) == 0;
}

std::optional<nlopt::algorithm> algorithm_from_id(std::string_view name) {
  std::string upper(name);
  for (char& ch : upper) ch = char(std::toupper(static_cast<unsigned char>(ch)));
  for (int i = 0; i < int(nlopt::NUM_ALGORITHMS); ++i)
    if (algorithm_id(nlopt::algorithm(i)) == upper) return nlopt::algorithm(i);
  return std::nullopt;
}

std::string result_name(nlopt::result r) {
  const char* s = nlopt_result_to_string(nlopt_result(r));
  return s ? std::string(s) : std::to_string(int(r));
}

NloptResult minimise(const NloptProblem& problem, const std::vector<double>& x0,
                     const NloptOptions& options) {
  const std::string name = algorithm_id(options.algorithm);
  const std::size_t n = problem.lower.size();
  if (n == 0) throw NloptError(name + ": empty problem (no variables)");
  if (problem.upper.size() != n || x0.size() != n)
    throw NloptError(name + ": lower, upper and x0 must have the same size");
  if (!problem.function) throw NloptError(name + ": no problem function");
  if (problem.constraints < 0) throw NloptError(name + ": negative constraint count");
  if (options.max_evaluations <= 0) throw NloptError(name + ": max_evaluations must be > 0");
  if (!(options.max_seconds >= 0)) throw NloptError(name + ": max_seconds must be >= 0");
  if (!options.initial_step.empty() && options.initial_step.size() != n)
    throw NloptError(name + ": initial_step must be empty or of size n");
  for (std::size_t i = 0; i < n; ++i) {
    if (!(problem.lower[i] <= problem.upper[i]))
      throw NloptError(name + ": lower[" + std::to_string(i) + "] > upper[" + std::to_string(i) +
                       "]");
    if (!(x0[i] >= problem.lower[i] && x0[i] <= problem.upper[i]))
      throw NloptError(name + ": x0[" + std::to_string(i) + "] = " + std::to_string(x0[i]) +
                       " is outside the bounds");
    if (is_global(options.algorithm) &&
        !(std::isfinite(problem.lower[i]) && std::isfinite(problem.upper[i])))
      throw NloptError(name + ": global algorithms need finite bounds");
  }
  const bool native_possible = supports_inequality_constraints(options.algorithm);
  if (options.constraint_mode == ConstraintMode::kNative && problem.constraints > 0 &&
      !native_possible)
    throw NloptError(name + " does not support nonlinear inequality constraints");

  Context ctx;
  ctx.problem = &problem;
  ctx.options = &options;
  ctx.n = int(n);
  ctx.m = problem.constraints;
  ctx.penalised = problem.constraints > 0 &&
                  (options.constraint_mode == ConstraintMode::kPenalty || !native_possible);

  OptHandle opt(nlopt_create(nlopt_algorithm(options.algorithm), unsigned(n)));
  if (!opt) throw NloptError(name + ": nlopt_create failed");
  ctx.opt = opt.get();
  check(nlopt_set_lower_bounds(opt.get(), problem.lower.data()), opt.get(), name + " bounds");
  check(nlopt_set_upper_bounds(opt.get(), problem.upper.data()), opt.get(), name + " bounds");
  check(nlopt_set_min_objective(opt.get(), objective_trampoline, &ctx), opt.get(),
        name + " objective");
  if (problem.constraints > 0 && !ctx.penalised) {
    const std::vector<double> tol(std::size_t(problem.constraints), problem.feasibility_tolerance);
    check(nlopt_add_inequality_mconstraint(opt.get(), unsigned(problem.constraints),
                                           constraint_trampoline, &ctx, tol.data()),
          opt.get(), name + " constraints");
  }
  if (options.ftol_rel > 0) nlopt_set_ftol_rel(opt.get(), options.ftol_rel);
  if (options.xtol_rel > 0) nlopt_set_xtol_rel(opt.get(), options.xtol_rel);
  // The layer enforces the budgets; NLopt's own limits are a backstop one evaluation later.
  nlopt_set_maxeval(opt.get(), int(std::min<long>(options.max_evaluations + 1, 2000000000L)));
  if (options.max_seconds > 0) nlopt_set_maxtime(opt.get(), options.max_seconds * 1.05 + 0.01);
  if (!options.initial_step.empty())
    check(nlopt_set_initial_step(opt.get(), options.initial_step.data()), opt.get(),
          name + " initial step");
  if (options.population > 0) nlopt_set_population(opt.get(), options.population);
  if (needs_local_optimizer(options.algorithm)) {
    OptHandle local(nlopt_create(nlopt_algorithm(options.local_algorithm), unsigned(n)));
    if (!local) throw NloptError(name + ": nlopt_create (local) failed");
    nlopt_set_ftol_rel(local.get(), options.ftol_rel > 0 ? options.ftol_rel : 1e-8);
    nlopt_set_xtol_rel(local.get(), options.xtol_rel > 0 ? options.xtol_rel : 1e-6);
    check(nlopt_set_local_optimizer(opt.get(), local.get()), opt.get(), name + " local optimizer");
  }
  if (options.seed) nlopt_srand(*options.seed);

  std::vector<double> x = x0;
  double f = HUGE_VAL;
  ctx.start = ctx.last_progress = Clock::now();
  const nlopt_result r = nlopt_optimize(opt.get(), x.data(), &f);

  if (ctx.error) {
    throw NloptError(name + ": the problem function threw: " + ctx.error_message, ctx.error);
  }
  if (r == NLOPT_INVALID_ARGS) {
    const char* msg = nlopt_get_errmsg(opt.get());
    throw NloptError(name + ": invalid arguments" + (msg ? std::string(": ") + msg : ""));
  }
  if (r == NLOPT_OUT_OF_MEMORY) throw NloptError(name + ": out of memory");

  NloptResult out;
  out.constraints_native = problem.constraints > 0 && !ctx.penalised;
  out.code = nlopt::result(r);
  if (r == NLOPT_FORCED_STOP && ctx.budget_stop != NLOPT_SUCCESS)
    out.code = nlopt::result(ctx.budget_stop);
  out.code_name = result_name(out.code);

  // Re-check the returned point (outside the budget: the re-check is always made).
  bool finite_x = true;
  for (const double xi : x) finite_x = finite_x && std::isfinite(xi);
  if (!finite_x) x = ctx.have_any ? ctx.least_x : x0;
  const NloptEvaluation& fin = ctx.evaluate(x, false, false);
  if (ctx.error)
    throw NloptError(name + ": the problem function threw: " + ctx.error_message, ctx.error);
  out.final_x = x;
  out.final_f = fin.f;
  out.final_max_violation = max_violation_of(fin.c);
  out.final_feasible =
      std::isfinite(fin.f) && out.final_max_violation <= problem.feasibility_tolerance;

  if (ctx.have_feasible) {
    out.x = ctx.best_x;
    out.f = ctx.best.f;
    out.c = ctx.best.c;
    out.feasible = true;
  } else {
    out.x = ctx.least_x;
    out.f = ctx.least.f;
    out.c = ctx.least.c;
    out.feasible = false;
  }
  out.max_violation = max_violation_of(out.c);
  out.evaluations = ctx.evaluations;
  out.seconds = ctx.elapsed();
  return out;
}

}  // namespace slvs::inline solvers
