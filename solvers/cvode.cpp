#include <slvs/solvers/cvode.hpp>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_types.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <cstdlib>
#include <exception>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace slvs::inline solvers {
namespace {

static_assert(std::is_same_v<sunrealtype, double>, "SUNDIALS must be built in double precision");

// Owning handles, one deleter per SUNDIALS object kind.
struct ContextDeleter {
  void operator()(SUNContext ctx) const noexcept { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const noexcept { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix a) const noexcept { SUNMatDestroy(a); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver ls) const noexcept { SUNLinSolFree(ls); }
};
struct CvodeDeleter {
  void operator()(void* mem) const noexcept { CVodeFree(&mem); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolverPtr =
    std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;
using CvodeMemPtr = std::unique_ptr<void, CvodeDeleter>;

std::string FlagName(int flag) {
  char* name = CVodeGetReturnFlagName(flag);  // malloc'd by SUNDIALS
  if (name == nullptr) return "CV_FLAG(" + std::to_string(flag) + ")";
  std::string result(name);
  std::free(name);
  return result;
}

std::string FormatTime(double t) {
  std::ostringstream out;
  out.precision(17);
  out << t;
  return out.str();
}

bool IsFinite(double v) {
  return std::isfinite(v);
}

}  // namespace

struct CvodeIntegrator::Impl {
  int n;
  OdeRhs rhs;
  CvodeOptions options;
  int nroots = 0;
  OdeRoots roots;
  std::vector<int> directions;

  // Declared in creation order: destroyed in reverse (CVODE memory first, context last).
  ContextPtr context;
  VectorPtr y;  // current state; also CVODE's yout
  MatrixPtr matrix;
  LinearSolverPtr linear_solver;
  CvodeMemPtr cvode;

  bool cvode_allocated = false;  // CVodeInit done (later resets use CVodeReInit)
  bool initialized = false;      // the last reset() succeeded: advance() may run
  double t_current = 0.0;
  long steps_offset = 0;  // counters carried over CVodeReInit calls made by set_roots()
  long rhs_offset = 0;

  // Preallocated callback buffers: the hot path copies but never allocates.
  Eigen::VectorXd x_buf, dxdt_buf, g_buf;
  Eigen::VectorXd x_saved;  // state at the start of advance(), for failure reporting
  std::vector<int> roots_found;

  // Per-advance diagnostics.
  std::exception_ptr callback_exception;
  std::string callback_message;  // our own unrecoverable-callback diagnosis
  std::string cvode_message;     // last CVODE error message
  bool rhs_nonfinite = false;
  double rhs_nonfinite_t = 0.0;

  void ClearDiagnostics() {
    callback_exception = nullptr;
    callback_message.clear();
    cvode_message.clear();
    rhs_nonfinite = false;
  }

  // Throws std::runtime_error on a failed set-up call.
  void Check(int flag, const char* what) const {
    if (flag >= 0) return;
    std::string text = std::string("CvodeIntegrator: ") + what + " failed (" + FlagName(flag) + ")";
    if (!cvode_message.empty()) text += ": " + cvode_message;
    throw std::runtime_error(text);
  }

  void StoreException() noexcept {
    if (!callback_exception) callback_exception = std::current_exception();
  }

  // Calls a user callback f(t, x, out) at x = y. When f resized `out` (it must keep `size`
  // entries), records "<what> to N (<before><size><after>)", restores the size and returns -1;
  // else returns f's code. The message is built only then (this runs at every evaluation).
  template <class Callback>
  int CallUser(Callback& f, sunrealtype t, N_Vector y, Eigen::VectorXd& out, Eigen::Index size,
               const char* what, const char* before, const char* after) {
    x_buf = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(y), n);
    const int ret = f(t, x_buf, out);
    if (out.size() != size) {
      callback_message = std::string(what) + " to " + std::to_string(out.size()) + " (" + before +
                         std::to_string(size) + after + ")";
      out.resize(size);
      return -1;
    }
    return ret;
  }

  static int RhsTrampoline(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) noexcept {
    auto* self = static_cast<Impl*>(user_data);
    try {
      const int ret = self->CallUser(self->rhs, t, y, self->dxdt_buf, self->n,
                                     "right-hand side resized dxdt", "dimension ", "");
      if (ret != 0) return ret;
      if (!self->dxdt_buf.allFinite()) {
        self->rhs_nonfinite = true;
        self->rhs_nonfinite_t = t;
        return 1;  // recoverable: CVODE retries with a smaller step
      }
      Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(ydot), self->n) = self->dxdt_buf;
      return 0;
    } catch (...) {
      self->StoreException();
      return -1;
    }
  }

  static int RootTrampoline(sunrealtype t, N_Vector y, sunrealtype* gout,
                            void* user_data) noexcept {
    auto* self = static_cast<Impl*>(user_data);
    try {
      const int ret = self->CallUser(self->roots, t, y, self->g_buf, self->nroots,
                                     "root function resized g", "", " roots");
      if (ret != 0) return ret;
      for (int i = 0; i < self->nroots; ++i) {
        if (!IsFinite(self->g_buf[i])) {
          // Unrecoverable: a NaN can make the root search loop forever.
          std::ostringstream out;
          out << "root function " << i << " returned a non-finite value (" << self->g_buf[i]
              << ") at t = " << FormatTime(t);
          self->callback_message = out.str();
          return -1;
        }
      }
      Eigen::Map<Eigen::VectorXd>(gout, self->nroots) = self->g_buf;
      return 0;
    } catch (...) {
      self->StoreException();
      return -1;
    }
  }

  static void ErrorHandler(int error_code, const char* /*module*/, const char* function, char* msg,
                           void* eh_data) noexcept {
    if (error_code == CV_WARNING) return;  // warnings are dropped, errors kept
    auto* self = static_cast<Impl*>(eh_data);
    try {
      self->cvode_message = std::string(function ? function : "CVODE") + ": " + (msg ? msg : "");
    } catch (...) {
    }
  }

  // Applies the root settings (after CVodeInit / CVodeReInit).
  void ApplyRoots() {
    Check(CVodeRootInit(cvode.get(), nroots, nroots > 0 ? &RootTrampoline : nullptr),
          "CVodeRootInit");
    if (nroots == 0) return;
    std::vector<int> dir = directions.empty() ? std::vector<int>(nroots, 0) : directions;
    Check(CVodeSetRootDirection(cvode.get(), dir.data()), "CVodeSetRootDirection");
    Check(CVodeSetNoInactiveRootWarn(cvode.get()), "CVodeSetNoInactiveRootWarn");
  }

  long RawSteps() const {
    long nst = 0;
    if (initialized) CVodeGetNumSteps(cvode.get(), &nst);
    return nst;
  }
  long RawRhsEvaluations() const {
    long nfe = 0, nfe_ls = 0;
    if (initialized) {
      CVodeGetNumRhsEvals(cvode.get(), &nfe);
      CVodeGetNumLinRhsEvals(cvode.get(), &nfe_ls);
    }
    return nfe + nfe_ls;
  }

  Eigen::Map<Eigen::VectorXd> State() { return {N_VGetArrayPointer(y.get()), n}; }
};

CvodeIntegrator::CvodeIntegrator(int dimension, OdeRhs rhs, CvodeOptions options) {
  if (dimension <= 0) throw std::invalid_argument("CvodeIntegrator: dimension must be > 0");
  if (!rhs) throw std::invalid_argument("CvodeIntegrator: rhs must not be empty");
  if (!(options.rtol > 0.0) || !IsFinite(options.rtol))
    throw std::invalid_argument("CvodeIntegrator: options.rtol must be finite and > 0");
  if (!(options.atol > 0.0) || !IsFinite(options.atol))
    throw std::invalid_argument("CvodeIntegrator: options.atol must be finite and > 0");
  if (options.max_steps <= 0)
    throw std::invalid_argument("CvodeIntegrator: options.max_steps must be > 0");
  if (!(options.max_step >= 0.0) || !IsFinite(options.max_step))
    throw std::invalid_argument("CvodeIntegrator: options.max_step must be finite and >= 0");
  if (!(options.initial_step >= 0.0) || !IsFinite(options.initial_step))
    throw std::invalid_argument("CvodeIntegrator: options.initial_step must be finite and >= 0");

  impl_ = std::make_unique<Impl>();
  Impl& d = *impl_;
  d.n = dimension;
  d.rhs = std::move(rhs);
  d.options = options;
  d.x_buf.resize(dimension);
  d.dxdt_buf.resize(dimension);
  d.x_saved.resize(dimension);

  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0 || ctx == nullptr)
    throw std::runtime_error("CvodeIntegrator: SUNContext_Create failed");
  d.context.reset(ctx);

  d.y.reset(N_VNew_Serial(dimension, ctx));
  if (!d.y) throw std::runtime_error("CvodeIntegrator: N_VNew_Serial failed");
  d.State().setZero();

  d.matrix.reset(SUNDenseMatrix(dimension, dimension, ctx));
  if (!d.matrix) throw std::runtime_error("CvodeIntegrator: SUNDenseMatrix failed");
  d.linear_solver.reset(SUNLinSol_Dense(d.y.get(), d.matrix.get(), ctx));
  if (!d.linear_solver) throw std::runtime_error("CvodeIntegrator: SUNLinSol_Dense failed");

  d.cvode.reset(CVodeCreate(options.method == CvodeMethod::kBdf ? CV_BDF : CV_ADAMS, ctx));
  if (!d.cvode) throw std::runtime_error("CvodeIntegrator: CVodeCreate failed");
  d.Check(CVodeSetErrHandlerFn(d.cvode.get(), &Impl::ErrorHandler, &d), "CVodeSetErrHandlerFn");
  d.Check(CVodeSetUserData(d.cvode.get(), &d), "CVodeSetUserData");
}

CvodeIntegrator::~CvodeIntegrator() = default;
CvodeIntegrator::CvodeIntegrator(CvodeIntegrator&&) noexcept = default;
CvodeIntegrator& CvodeIntegrator::operator=(CvodeIntegrator&&) noexcept = default;

CvodeIntegrator::Impl& CvodeIntegrator::impl() const {
  if (!impl_) throw std::logic_error("CvodeIntegrator: use of a moved-from object");
  return *impl_;
}

int CvodeIntegrator::dimension() const {
  return impl().n;
}

void CvodeIntegrator::set_roots(int count, OdeRoots roots, std::vector<int> directions) {
  Impl& d = impl();
  if (count < 0) throw std::invalid_argument("CvodeIntegrator::set_roots: count must be >= 0");
  if (count > 0 && !roots)
    throw std::invalid_argument("CvodeIntegrator::set_roots: roots must not be empty");
  if (!directions.empty() && static_cast<int>(directions.size()) != count)
    throw std::invalid_argument(
        "CvodeIntegrator::set_roots: directions must be empty or of size count");
  for (int dir : directions) {
    if (dir < -1 || dir > 1)
      throw std::invalid_argument(
          "CvodeIntegrator::set_roots: directions entries must be -1, 0 or +1");
  }
  d.nroots = count;
  d.roots = count > 0 ? std::move(roots) : OdeRoots{};
  d.directions = std::move(directions);
  d.g_buf.resize(count);
  d.roots_found.assign(count, 0);
  if (!d.initialized) return;  // applied by reset()

  // Changing the root functions mid-run: restart CVODE at the current point so that the new
  // functions are evaluated there first (CVODE only initialises them at the first step).
  d.ClearDiagnostics();
  d.steps_offset += d.RawSteps();
  d.rhs_offset += d.RawRhsEvaluations();
  d.initialized = false;  // until the restart succeeded
  d.Check(CVodeReInit(d.cvode.get(), d.t_current, d.y.get()), "CVodeReInit");
  d.ApplyRoots();
  d.initialized = true;
}

void CvodeIntegrator::reset(double t0, const Eigen::VectorXd& x0) {
  Impl& d = impl();
  if (!IsFinite(t0)) throw std::invalid_argument("CvodeIntegrator::reset: t0 must be finite");
  if (x0.size() != d.n) {
    throw std::invalid_argument("CvodeIntegrator::reset: x0 has size " + std::to_string(x0.size()) +
                                ", expected " + std::to_string(d.n));
  }
  if (!x0.allFinite()) throw std::invalid_argument("CvodeIntegrator::reset: x0 must be finite");

  d.ClearDiagnostics();
  d.State() = x0;
  void* mem = d.cvode.get();
  d.initialized = false;  // until every call below succeeded
  if (!d.cvode_allocated) {
    d.Check(CVodeInit(mem, &Impl::RhsTrampoline, t0, d.y.get()), "CVodeInit");
    d.cvode_allocated = true;
    d.Check(CVodeSetLinearSolver(mem, d.linear_solver.get(), d.matrix.get()),
            "CVodeSetLinearSolver");
    d.Check(CVodeSStolerances(mem, d.options.rtol, d.options.atol), "CVodeSStolerances");
    d.Check(CVodeSetMaxStep(mem, d.options.max_step), "CVodeSetMaxStep");        // 0 = unbounded
    d.Check(CVodeSetInitStep(mem, d.options.initial_step), "CVodeSetInitStep");  // 0 = estimate
  } else {
    d.Check(CVodeReInit(mem, t0, d.y.get()), "CVodeReInit");
  }
  d.ApplyRoots();
  d.t_current = t0;
  d.steps_offset = 0;
  d.rhs_offset = 0;
  d.initialized = true;
}

CvodeIntegrator::Result CvodeIntegrator::advance(double t_out, Eigen::VectorXd& x) {
  Impl& d = impl();
  if (!d.initialized) throw std::logic_error("CvodeIntegrator::advance: call reset() first");
  if (!IsFinite(t_out))
    throw std::invalid_argument("CvodeIntegrator::advance: t_out must be finite");
  x.resize(d.n);
  d.ClearDiagnostics();
  void* mem = d.cvode.get();

  Result result{Result::Status::kReachedTime, d.t_current, {}, CV_SUCCESS, {}};
  if (t_out == d.t_current) {
    x = d.State();
    return result;
  }

  // Step budget: CVODE's mxstep counts per call, so hand it what is left. With nothing left,
  // CVODE may still interpolate inside the step already taken (mxstep 1 takes no new step then).
  const long remaining = d.options.max_steps - steps();
  long mxstep = remaining;
  if (remaining <= 0) {
    sunrealtype tn = d.t_current;
    CVodeGetCurrentTime(mem, &tn);
    const bool within_last_step = (t_out - d.t_current) * (tn - t_out) >= 0.0 && tn != d.t_current;
    if (!within_last_step) {
      x = d.State();
      result.status = Result::Status::kFailure;
      result.flag = CV_TOO_MUCH_WORK;
      result.message = "max_steps budget of " + std::to_string(d.options.max_steps) +
                       " internal steps exhausted at t = " + FormatTime(d.t_current);
      return result;
    }
    mxstep = 1;
  }
  d.Check(CVodeSetMaxNumSteps(mem, mxstep), "CVodeSetMaxNumSteps");

  d.x_saved = d.State();
  const long steps_before = d.RawSteps();
  sunrealtype t_reached = d.t_current;
  const int flag = CVode(mem, t_out, d.y.get(), &t_reached, CV_NORMAL);
  result.flag = flag;

  if (flag >= 0) {
    d.t_current = t_reached;
    result.t = t_reached;
    x = d.State();
    if (flag == CV_ROOT_RETURN) {
      result.status = Result::Status::kRoot;
      d.Check(CVodeGetRootInfo(mem, d.roots_found.data()), "CVodeGetRootInfo");
      for (int i = 0; i < d.nroots; ++i) {
        if (d.roots_found[i] != 0) result.roots.push_back(i);
      }
    }
    return result;
  }

  // Failure: CVODE keeps its last successful point (tn, zn[0]); report that state. yout is not
  // reliable on every failure path, so read the point back explicitly. If this call took no
  // successful step, the point is where the call started (CVodeGetDky would divide by h = 0
  // before the first step).
  result.status = Result::Status::kFailure;
  sunrealtype tn = d.t_current;
  bool recovered = false;
  if (d.RawSteps() > steps_before && CVodeGetCurrentTime(mem, &tn) == CV_SUCCESS &&
      CVodeGetDky(mem, tn, 0, d.y.get()) == CV_SUCCESS && d.State().allFinite()) {
    d.t_current = tn;
    recovered = true;
  }
  if (!recovered) d.State() = d.x_saved;
  result.t = d.t_current;
  x = d.State();

  if (d.callback_exception) {
    try {
      std::rethrow_exception(d.callback_exception);
    } catch (const std::exception& e) {
      result.message = e.what();
    } catch (...) {
      result.message = "unknown exception thrown by a callback";
    }
  } else if (!d.callback_message.empty()) {
    result.message = d.callback_message;
  } else {
    if (flag == CV_TOO_MUCH_WORK) {
      result.message = "max_steps budget of " + std::to_string(d.options.max_steps) +
                       " internal steps exhausted at t = " + FormatTime(result.t);
    } else {
      result.message = FlagName(flag);
      if (!d.cvode_message.empty()) result.message += ": " + d.cvode_message;
    }
    if (d.rhs_nonfinite) {
      result.message += " (the right-hand side returned non-finite values, last at t = " +
                        FormatTime(d.rhs_nonfinite_t) + ")";
    }
  }
  d.callback_exception = nullptr;
  return result;
}

long CvodeIntegrator::steps() const {
  const Impl& d = impl();
  return d.steps_offset + d.RawSteps();
}

long CvodeIntegrator::rhs_evaluations() const {
  const Impl& d = impl();
  return d.rhs_offset + d.RawRhsEvaluations();
}

double CvodeIntegrator::last_step() const {
  const Impl& d = impl();
  sunrealtype h = 0.0;
  if (d.initialized) CVodeGetLastStep(d.cvode.get(), &h);
  return h;
}

double CvodeIntegrator::current_time() const {
  return impl().t_current;
}

}  // namespace slvs::inline solvers
