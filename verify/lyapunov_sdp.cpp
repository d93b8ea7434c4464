#include <slvs/verify/lyapunov_sdp.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include <slvs/verify/lyapunov.hpp>

namespace slvs::inline verify {
namespace {

using solvers::LmiBlock;
using solvers::LmiProblem;
using solvers::SdpResult;
using solvers::SdpStatus;

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- Validation ----------------------------------------------------------------------------

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

void check_linearisations(const std::vector<Eigen::MatrixXd>& As, Eigen::Index n,
                          const std::string& where) {
  for (std::size_t j = 0; j < As.size(); ++j) {
    const std::string name = where + "[" + std::to_string(j) + "]";
    require(As[j].rows() == n && As[j].cols() == n,
            name + " is " + std::to_string(As[j].rows()) + "x" + std::to_string(As[j].cols()) +
                ", expected " + std::to_string(n) + "x" + std::to_string(n));
    require(As[j].allFinite(), name + " has non-finite entries");
  }
}

void check_sdp_options(const solvers::SdpOptions& o, const std::string& where) {
  require(o.tolerance > 0.0 && std::isfinite(o.tolerance), where + ".sdp.tolerance must be > 0");
  require(o.max_iterations > 0, where + ".sdp.max_iterations must be > 0");
}

// ---- Symmetric matrix variables ------------------------------------------------------------

// The SDP variables of a symmetric n x n matrix Q: its upper triangle, row by row, with the
// basis matrices E_v (E_ii = e_i e_i', E_ij = e_i e_j' + e_j e_i'), Q = sum_v y_v E_v.
std::vector<Eigen::MatrixXd> symmetric_basis(Eigen::Index n) {
  std::vector<Eigen::MatrixXd> basis;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i; j < n; ++j) {
      Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, n);
      E(i, j) = E(j, i) = 1.0;
      basis.push_back(E);
    }
  return basis;
}

Eigen::MatrixXd from_variables(const std::vector<Eigen::MatrixXd>& basis,
                               const Eigen::VectorXd& y) {
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(basis[0].rows(), basis[0].cols());
  for (std::size_t v = 0; v < basis.size(); ++v) Q += y(Eigen::Index(v)) * basis[v];
  return Q;
}

// c_v = tr(W E_v): the coefficients of the linear objective tr(W Q).
Eigen::VectorXd trace_objective(const std::vector<Eigen::MatrixXd>& basis,
                                const Eigen::MatrixXd& W) {
  Eigen::VectorXd c(Eigen::Index(basis.size()));
  for (std::size_t v = 0; v < basis.size(); ++v) c(Eigen::Index(v)) = (W * basis[v]).trace();
  return c;
}

// -(A' Q + Q A + 2 mu Q) >= 0, divided by the size of A (a positive factor: the same LMI).
LmiBlock decay_block(const Eigen::MatrixXd& A, double mu,
                     const std::vector<Eigen::MatrixXd>& basis) {
  const Eigen::Index n = A.rows();
  const double scale = 1.0 / std::max(A.cwiseAbs().maxCoeff() + mu, 1e-300);
  LmiBlock block{Eigen::MatrixXd::Zero(n, n), {}};
  for (const Eigen::MatrixXd& E : basis) {
    const Eigen::MatrixXd AE = A.transpose() * E;  // A'E + (A'E)' is symmetric to the bit
    block.F.push_back(-scale * (AE + AE.transpose() + 2.0 * mu * E));
  }
  return block;
}

// [[1, g'], [g, Q]] >= 0, i.e. g' Q^-1 g <= 1: {s : s'Qs <= 1} inside {|g's| <= 1}.
LmiBlock cut_block(const Eigen::VectorXd& g, const std::vector<Eigen::MatrixXd>& basis) {
  const Eigen::Index n = g.size();
  LmiBlock block{Eigen::MatrixXd::Zero(n + 1, n + 1), {}};
  block.F0(0, 0) = 1.0;
  block.F0.block(1, 0, n, 1) = g;
  block.F0.block(0, 1, 1, n) = g.transpose();
  for (const Eigen::MatrixXd& E : basis) {
    Eigen::MatrixXd F = Eigen::MatrixXd::Zero(n + 1, n + 1);
    F.block(1, 1, n, n) = E;
    block.F.push_back(F);
  }
  return block;
}

std::string number(double x) {  // 9 significant digits
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", x);
  return text;
}

bool accepted(const SdpResult& r) {
  return r.status == SdpStatus::kSolved || r.status == SdpStatus::kPartialSuccess;
}

bool positive_definite(const Eigen::MatrixXd& Q) {
  return Q.allFinite() && Eigen::LLT<Eigen::MatrixXd>(Q).info() == Eigen::Success;
}

double log_det(const Eigen::MatrixXd& Q) {
  const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(Q).matrixL();
  return 2.0 * L.diagonal().array().log().sum();
}

// ---- max_common_decay ----------------------------------------------------------------------

// A diagonal similarity t making t^-1 M t's off-diagonal row and column sums alike (Osborne's
// balancing of M = sum_j |A_j|), in powers of two so that it is exact.
Eigen::VectorXd balancing(const std::vector<Eigen::MatrixXd>& As) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(As[0].rows(), As[0].cols());
  for (const Eigen::MatrixXd& A : As) M += A.cwiseAbs();
  const Eigen::Index n = M.rows();
  Eigen::VectorXd t = Eigen::VectorXd::Ones(n);
  for (int sweep = 0; sweep < 50; ++sweep) {
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double column = M.col(i).sum() - M(i, i), row = M.row(i).sum() - M(i, i);
      if (!(column > 0.0 && row > 0.0)) continue;
      const double f = std::exp2(std::round(0.5 * std::log2(row / column)));
      if (f == 1.0) continue;
      M.col(i) *= f;
      M.row(i) /= f;
      t(i) *= f;
      changed = true;
    }
    if (!changed) break;
  }
  return t;
}

double spectral_bound(const Eigen::MatrixXd& A) {  // -max Re eig A
  return -Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues().real().maxCoeff();
}

// One bisection step: min trace Q s.t. Q >= I and the decay LMIs of the scaled family.
struct DecayStep {
  SdpResult sdp;
  Eigen::MatrixXd Q;  // empty unless CSDP solved it and Q is positive definite
};

DecayStep decay_feasibility(const std::vector<Eigen::MatrixXd>& As, double mu,
                            const std::vector<Eigen::MatrixXd>& basis,
                            const solvers::SdpOptions& options) {
  const Eigen::Index n = As[0].rows();
  LmiProblem p;
  p.c = trace_objective(basis, Eigen::MatrixXd::Identity(n, n));
  p.blocks.push_back({-Eigen::MatrixXd::Identity(n, n), basis});
  for (const Eigen::MatrixXd& A : As) p.blocks.push_back(decay_block(A, mu, basis));
  DecayStep step{solvers::solve_lmi(p, options), {}};
  if (accepted(step.sdp)) {
    const Eigen::MatrixXd Q = from_variables(basis, step.sdp.y);
    if (positive_definite(Q)) step.Q = Q;
  }
  return step;
}

Eigen::MatrixXd unit_determinant(const Eigen::MatrixXd& P) {
  return P / std::exp(log_det(P) / double(P.rows()));
}

}  // namespace

MaxDecayResult max_common_decay(const std::vector<Eigen::MatrixXd>& As,
                                const MaxDecayOptions& options) {
  require(!As.empty(), "max_common_decay: linearisations is empty");
  const Eigen::Index n = As[0].rows();
  require(n >= 1, "max_common_decay: linearisations[0] is empty");
  check_linearisations(As, n, "max_common_decay: linearisations");
  require(options.tolerance > 0.0 && std::isfinite(options.tolerance),
          "max_common_decay: options.tolerance must be > 0");
  require(options.max_sdps > 0, "max_common_decay: options.max_sdps must be > 0");
  check_sdp_options(options.sdp, "max_common_decay: options");

  MaxDecayResult out;
  double top = kInf;
  std::size_t slowest = 0;
  for (std::size_t j = 0; j < As.size(); ++j) {
    const double s = spectral_bound(As[j]);
    if (s < top) top = s, slowest = j;
  }
  out.mu_upper = top;
  if (!(top > 0.0)) {
    out.detail = "linearisations[" + std::to_string(slowest) +
                 "] is not Hurwitz (max Re eig = " + number(-top) + ")";
    return out;
  }

  // Scaled family: B_j = t^-1 A_j t / tau (V = d'Pd = s' (t P t) s with d = t s; time in units
  // of 1/tau). A P for B with rate m is t^-1 P t^-1 for A with rate tau m.
  const Eigen::VectorXd t = balancing(As);
  std::vector<Eigen::MatrixXd> Bs;
  double tau = 0.0;
  for (const Eigen::MatrixXd& A : As) {
    Bs.push_back(t.cwiseInverse().asDiagonal() * A * t.asDiagonal());
    tau = std::max(tau, Bs.back().cwiseAbs().maxCoeff());
  }
  for (Eigen::MatrixXd& B : Bs) B /= tau;
  const std::vector<Eigen::MatrixXd> basis = symmetric_basis(n);
  auto to_original = [&](const Eigen::MatrixXd& Q) {
    return Eigen::MatrixXd(t.cwiseInverse().asDiagonal() * Q * t.cwiseInverse().asDiagonal());
  };
  auto certified_rate = [&](const Eigen::MatrixXd& P) { return -0.5 * decay_rate(P, As); };

  // mu = 0 first: no common Lyapunov function at all ends the search there.
  DecayStep step = decay_feasibility(Bs, 0.0, basis, options.sdp);
  ++out.sdps;
  if (step.Q.size() == 0) {
    out.detail = "no common quadratic Lyapunov function (mu = 0: " + step.sdp.detail + ")";
    return out;
  }
  Eigen::MatrixXd best = to_original(step.Q);
  out.mu = certified_rate(best);
  double lo = std::clamp(out.mu, 0.0, top), hi = top;
  std::string last_failure;
  while (hi - lo > options.tolerance * top && out.sdps < options.max_sdps) {
    const double mid = 0.5 * (lo + hi);
    step = decay_feasibility(Bs, mid / tau, basis, options.sdp);
    ++out.sdps;
    if (step.Q.size() == 0) {
      hi = mid;
      if (step.sdp.status != SdpStatus::kDualInfeasible) last_failure = step.sdp.detail;
      continue;
    }
    const Eigen::MatrixXd P = to_original(step.Q);
    const double rate = certified_rate(P);
    if (rate > out.mu) best = P, out.mu = rate;
    lo = std::min(std::max(mid, rate), hi);
  }
  out.mu_upper = hi;
  out.feasible = out.mu > 0.0;
  if (out.feasible) out.P = unit_determinant(best);
  out.detail = std::string(out.feasible ? "common Lyapunov function" : "only mu <= 0 found") +
               ", bracket [" + number(lo) + ", " + number(hi) + "] after " +
               std::to_string(out.sdps) + " SDPs" +
               (last_failure.empty() ? "" : "; last CSDP failure: " + last_failure);
  return out;
}

LyapunovShapeResult lyapunov_shape(const LyapunovShapeProblem& problem,
                                   const LyapunovShapeOptions& options) {
  const Eigen::VectorXd& r = problem.box_radii;
  const Eigen::Index n = r.size();
  require(n >= 1, "lyapunov_shape: box_radii is empty");
  for (Eigen::Index i = 0; i < n; ++i)
    require(std::isfinite(r(i)) && r(i) > 0.0,
            "lyapunov_shape: box_radii[" + std::to_string(i) + "] must be finite and > 0");
  check_linearisations(problem.linearisations, n, "lyapunov_shape: linearisations");
  require(std::isfinite(problem.mu) && problem.mu >= 0.0,
          "lyapunov_shape: mu must be finite and >= 0");
  for (std::size_t k = 0; k < problem.walls.size(); ++k) {
    const std::string name = "lyapunov_shape: walls[" + std::to_string(k) + "]";
    const HalfSpace& w = problem.walls[k];
    require(w.a.size() == n,
            name + ".a has size " + std::to_string(w.a.size()) + ", expected " + std::to_string(n));
    require(w.a.allFinite() && !w.a.isZero(0.0), name + ".a must be finite and nonzero");
    require(std::isfinite(w.b) && w.b > 0.0, name + ".b must be finite and > 0");
  }
  for (std::size_t m = 0; m < problem.excluded_points.size(); ++m) {
    const std::string name = "lyapunov_shape: excluded_points[" + std::to_string(m) + "]";
    const Eigen::VectorXd& d = problem.excluded_points[m];
    require(d.size() == n,
            name + " has size " + std::to_string(d.size()) + ", expected " + std::to_string(n));
    require(d.allFinite(), name + " has non-finite entries");
  }
  require(options.tolerance > 0.0 && std::isfinite(options.tolerance),
          "lyapunov_shape: options.tolerance must be > 0");
  require(options.max_iterations >= 0, "lyapunov_shape: options.max_iterations must be >= 0");
  check_sdp_options(options.sdp, "lyapunov_shape: options");

  LyapunovShapeResult out;
  for (std::size_t m = 0; m < problem.excluded_points.size(); ++m)
    if (problem.excluded_points[m].isZero(0.0)) {
      out.detail = "infeasible: excluded_points[" + std::to_string(m) + "] is the equilibrium";
      return out;
    }

  // Scaled coordinates s = D^-1 d (D = diag(r)), Q = D P D: dynamics D^-1 A D, cuts g with
  // g' Q^-1 g <= 1 (g = D a / b for a wall, e_i for the box), excluded points D^-1 d.
  const Eigen::VectorXd r_inv = r.cwiseInverse();
  const std::vector<Eigen::MatrixXd> basis = symmetric_basis(n);
  std::vector<LmiBlock> blocks;
  for (const Eigen::MatrixXd& A : problem.linearisations)
    blocks.push_back(decay_block(r_inv.asDiagonal() * A * r.asDiagonal(), problem.mu, basis));
  std::vector<Eigen::VectorXd> cuts;
  for (Eigen::Index i = 0; i < n; ++i) cuts.push_back(Eigen::VectorXd::Unit(n, i));
  for (const HalfSpace& w : problem.walls) cuts.push_back(r.cwiseProduct(w.a) / w.b);
  for (const Eigen::VectorXd& g : cuts) blocks.push_back(cut_block(g, basis));
  std::vector<Eigen::VectorXd> points;  // scaled, for the final check
  for (const Eigen::VectorXd& d : problem.excluded_points) {
    const Eigen::VectorXd s = r_inv.cwiseProduct(d);
    const double norm2 = s.squaredNorm();  // s'Qs >= 1, divided by |s|^2
    LmiBlock block{Eigen::MatrixXd::Constant(1, 1, -1.0 / norm2), {}};
    for (const Eigen::MatrixXd& E : basis)
      block.F.push_back(Eigen::MatrixXd::Constant(1, 1, s.dot(E * s) / norm2));
    blocks.push_back(block);
    points.push_back(s);
  }

  // The smallest factor >= 1 making the cuts and the excluded points hold exactly.
  auto polish = [&](Eigen::MatrixXd Q) {
    const Eigen::LLT<Eigen::MatrixXd> llt(Q);
    double factor = 1.0;
    for (const Eigen::VectorXd& g : cuts) factor = std::max(factor, g.dot(llt.solve(g)));
    for (const Eigen::VectorXd& s : points) factor = std::max(factor, 1.0 / s.dot(Q * s));
    return Eigen::MatrixXd(factor * Q);
  };
  // One SDP: argmin tr(W Q) over the constraints; empty when CSDP did not solve it.
  std::string failure;
  auto minimise_trace = [&](const Eigen::MatrixXd& W) {
    const SdpResult sdp = solvers::solve_lmi({trace_objective(basis, W), blocks}, options.sdp);
    ++out.sdps;
    const Eigen::MatrixXd Q = from_variables(basis, sdp.y);
    if (accepted(sdp) && positive_definite(Q)) return polish(Q);
    failure = sdp.detail + (accepted(sdp) ? " (Q not positive definite)" : "");
    return Eigen::MatrixXd();
  };

  const double log_det_D2 = 2.0 * r.array().log().sum();  // log det P = log det Q - this
  Eigen::MatrixXd Q = minimise_trace(Eigen::MatrixXd::Identity(n, n));
  if (Q.size() == 0) {
    out.detail =
        "infeasible: no positive definite P meets the decay LMIs (mu = " + number(problem.mu) +
        ") with the bounds; P_0: " + failure;
    return out;
  }
  out.feasible = true;
  double current = log_det(Q);
  out.log_det_history.push_back(current - log_det_D2);
  std::string stop = "max_iterations reached";
  while (out.iterations < options.max_iterations) {
    const Eigen::MatrixXd next = minimise_trace(Q.inverse());
    if (next.size() == 0) {
      stop = "step " + std::to_string(out.iterations + 1) + ": " + failure;
      break;
    }
    const double value = log_det(next);
    if (!(value <= current)) {  // the SDP's inaccuracy outweighs the gain: keep P_k
      out.converged = value - current <= options.tolerance;
      stop = "step " + std::to_string(out.iterations + 1) + " raised log det P by " +
             number(value - current) + " (rejected" +
             (out.converged ? ", within the tolerance: converged)" : ")");
      break;
    }
    Q = next;
    ++out.iterations;
    out.log_det_history.push_back(value - log_det_D2);
    const bool small = current - value <= options.tolerance;
    current = value;
    if (small) {
      stop = "converged";
      out.converged = true;
      break;
    }
  }
  out.P = r_inv.asDiagonal() * Q * r_inv.asDiagonal();
  out.P = 0.5 * (out.P + out.P.transpose());
  out.log_det = current - log_det_D2;
  out.decay_margin = problem.linearisations.empty()
                         ? kInf
                         : -(decay_rate(out.P, problem.linearisations) + 2.0 * problem.mu);
  out.detail = stop + " after " + std::to_string(out.iterations) + " steps, " +
               std::to_string(out.sdps) + " SDPs";
  return out;
}

}  // namespace slvs::inline verify
