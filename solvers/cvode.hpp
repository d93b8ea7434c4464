// CvodeIntegrator: a thin RAII layer over SUNDIALS CVODE (v6), for x' = f(t, x), x in R^n.
//
// Contract
// - reset(t0, x0) (re)starts the problem; it must be called before the first advance().
// - advance(t_out, x) integrates in CV_NORMAL mode towards t_out and returns
//     kReachedTime: t == t_out, x = x(t_out) (interpolated by CVODE);
//     kRoot:        a root function changed sign at t (between the previous return time and
//                   t_out); x = x(t); `roots` lists the indices that fired (ascending). The next
//                   advance() continues from t, so calling advance(t_out, x) again reaches t_out
//                   unless another root or a failure intervenes;
//     kFailure:     the integration stopped at t, x = x(t): CVODE's last successful internal
//                   step point, or the starting point of the call if it took no step. A later
//                   advance() continues from CVODE's internal state; reset() starts afresh.
//                   `flag` is the CVODE return flag and `message` says why: the text of an
//                   exception thrown by a callback, a non-finite root value, the exhausted
//                   "max_steps" budget, or CVODE's own error message. Exceptions are never
//                   rethrown and CVODE never prints to stderr.
// - Roots: set_roots(m, g, directions) makes CVODE locate sign changes of g_i(t, x), i < m.
//   directions[i] = +1 reports only rising crossings, -1 only falling ones, 0 (default) both.
//   A g_i that is exactly zero at t0 is inactive until it moves away from zero (CVODE's rule):
//   offset event functions so none is zero at t0.
// - Callbacks: the RHS returns 0 on success, > 0 for a recoverable failure (CVODE retries with a
//   smaller step), < 0 for an unrecoverable one. A non-finite dxdt counts as recoverable; a
//   non-finite g stops the integration (NaN in a root function can otherwise loop forever). The
//   output vectors arrive sized n (resp. m) with unspecified contents: fill every entry and do
//   not resize them. Callbacks run on the calling thread, inside advance().
// - options.max_steps bounds the internal steps taken since the last reset(), summed over all
//   advance() calls.
// - Both methods use Newton iteration with a dense matrix and a dense direct linear solver and
//   a difference-quotient Jacobian.
//
// The object is movable, not copyable; a moved-from object may only be destroyed or assigned
// to (other calls throw std::logic_error).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace slvs::inline solvers {

enum class CvodeMethod { kAdams, kBdf };

struct CvodeOptions {
  CvodeMethod method = CvodeMethod::kAdams;
  double rtol = 1e-8;         // relative tolerance, > 0
  double atol = 1e-10;        // scalar absolute tolerance, > 0
  long max_steps = 100000;    // internal steps allowed per reset(), summed over advance() calls
  double max_step = 0.0;      // 0 = CVODE default (unbounded)
  double initial_step = 0.0;  // 0 = CVODE default (estimated)
};

// Right-hand side: return 0 on success, >0 recoverable failure (CVODE retries with a smaller
// step), <0 unrecoverable.
using OdeRhs = std::function<int(double t, const Eigen::VectorXd& x, Eigen::VectorXd& dxdt)>;
// Root (event) functions: fill g (size nroots); CVODE locates sign changes.
using OdeRoots = std::function<int(double t, const Eigen::VectorXd& x, Eigen::VectorXd& g)>;

class CvodeIntegrator {
 public:
  // Throws std::invalid_argument (naming the argument) for dimension <= 0, an empty rhs, or
  // non-positive / non-finite tolerances, max_steps <= 0, negative / non-finite step sizes.
  CvodeIntegrator(int dimension, OdeRhs rhs, CvodeOptions options = {});
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;
  CvodeIntegrator(CvodeIntegrator&&) noexcept;
  CvodeIntegrator& operator=(CvodeIntegrator&&) noexcept;

  // Installs (count > 0) or removes (count == 0) root functions. directions is empty (all 0) or
  // has `count` entries in {-1, 0, +1}. May be called before or after reset(); it takes effect
  // from the current time.
  void set_roots(int count, OdeRoots roots, std::vector<int> directions = {});

  // (Re)initialises at (t0, x0): CVodeInit the first time, CVodeReInit afterwards. Resets the
  // step budget and the counters. Throws std::invalid_argument for a wrong size or non-finite
  // input.
  void reset(double t0, const Eigen::VectorXd& x0);

  struct Result {
    enum class Status { kReachedTime, kRoot, kFailure } status;
    double t;                // time reached
    std::vector<int> roots;  // indices of the root functions that fired (kRoot)
    int flag;                // CVODE return flag
    std::string message;     // why it failed (kFailure); empty otherwise
  };

  // Integrates towards t_out (see the contract above). x is resized to the dimension and holds
  // the state at Result::t. Throws std::logic_error before reset(), std::invalid_argument for a
  // non-finite t_out.
  Result advance(double t_out, Eigen::VectorXd& x);

  long steps() const;            // internal steps since the last reset()
  long rhs_evaluations() const;  // RHS calls since the last reset(), Jacobian ones included
  double last_step() const;      // size of the last internal step (0 before the first)
  double current_time() const;   // time of the state last returned (t0 after reset())
  int dimension() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;  // heap-stable: CVODE's user data points at it
  Impl& impl() const;
};

}  // namespace slvs::inline solvers
