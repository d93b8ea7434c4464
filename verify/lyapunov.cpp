#include <slvs/verify/lyapunov.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <unsupported/Eigen/KroneckerProduct>

#include <cmath>
#include <limits>
#include <stdexcept>

#include <slvs/solvers/nlopt_problem.hpp>

namespace slvs::inline verify {

Eigen::MatrixXd solve_lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q) {
  const int n = int(A.rows());
  if (A.cols() != n || Q.rows() != n || Q.cols() != n)
    throw std::invalid_argument("solve_lyapunov: A and Q must be square of the same size");
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  for (int i = 0; i < n; ++i)
    if (!(es.eigenvalues()(i).real() < 0.0))
      throw std::invalid_argument("solve_lyapunov: the linearisation is not Hurwitz (eigenvalue " +
                                  std::to_string(es.eigenvalues()(i).real()) + " + " +
                                  std::to_string(es.eigenvalues()(i).imag()) + "i)");
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd K =
      Eigen::kroneckerProduct(I, A.transpose()) + Eigen::kroneckerProduct(A.transpose(), I);
  const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(Q.data(), n * n);
  const Eigen::VectorXd p = K.fullPivLu().solve(-q);
  Eigen::MatrixXd P = Eigen::Map<const Eigen::MatrixXd>(p.data(), n, n);
  P = 0.5 * (P + P.transpose());
  Eigen::LLT<Eigen::MatrixXd> llt(P);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("solve_lyapunov: the solution is not positive definite");
  return P;
}

double sampled_level(const Eigen::MatrixXd& P, const Eigen::VectorXd& center,
                     const std::vector<LyapunovSample>& samples, double floor) {
  double vmax = 0.0;
  for (const auto& s : samples) {
    const Eigen::VectorXd d = s.x - center;
    vmax = std::max(vmax, d.dot(P * d));
  }
  double c = std::numeric_limits<double>::infinity();
  for (const auto& s : samples) {
    const Eigen::VectorXd d = s.x - center;
    const double V = d.dot(P * d);
    if (V < floor * vmax) continue;
    if (!s.valid || 2.0 * d.dot(P * s.f) >= 0.0) c = std::min(c, V);
  }
  return c;
}

double decay_rate(const Eigen::MatrixXd& P, const std::vector<Eigen::MatrixXd>& As) {
  Eigen::LLT<Eigen::MatrixXd> llt(P);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd L = llt.matrixL();
  const Eigen::MatrixXd Linv = L.inverse();
  double worst = -std::numeric_limits<double>::infinity();
  for (const Eigen::MatrixXd& A : As) {
    const Eigen::MatrixXd S = Linv * (P * A + A.transpose() * P) * Linv.transpose();
    worst =
        std::max(worst, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (S + S.transpose()))
                            .eigenvalues()
                            .maxCoeff());
  }
  return worst;
}

namespace {

Eigen::MatrixXd from_parameters(const std::vector<double>& q, int n) {
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, n);
  int k = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) L(i, j) = (i == j) ? std::exp(q[k++]) : q[k++];
  Eigen::MatrixXd P = L * L.transpose();
  return P / std::pow(P.determinant(), 1.0 / n);  // det P = 1
}

// The parameters of from_parameters for a P with det P = 1: the Cholesky factor's lower
// triangle, row by row, with the logarithm of its diagonal.
std::vector<double> to_parameters(const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(P).matrixL();
  std::vector<double> q;
  for (int i = 0; i < int(P.rows()); ++i)
    for (int j = 0; j <= i; ++j) q.push_back(i == j ? std::log(L(i, i)) : L(i, j));
  return q;
}

}  // namespace

Eigen::MatrixXd robust_lyapunov(const Eigen::MatrixXd& P0, const std::vector<Eigen::MatrixXd>& As,
                                long evaluations, unsigned seed) {
  const int n = int(P0.rows());
  const double det0 = P0.determinant();
  std::vector<double> q = to_parameters(P0 / std::pow(det0, 1.0 / n));
  const int dim = int(q.size());
  solvers::NloptProblem np;
  for (int i = 0; i < dim; ++i) np.lower.push_back(q[i] - 8.0), np.upper.push_back(q[i] + 8.0);
  np.function = [&](const std::vector<double>& x, bool, solvers::NloptEvaluation& out) {
    out.f = decay_rate(from_parameters(x, n), As);
  };
  solvers::NloptOptions no;
  no.algorithm = nlopt::LN_SBPLX;
  no.max_evaluations = evaluations;
  no.seed = seed;
  no.initial_step.assign(dim, 0.3);
  Eigen::MatrixXd best = P0;
  try {
    const solvers::NloptResult r = solvers::minimise(np, q, no);
    if (r.feasible && r.f < decay_rate(P0, As))
      best = from_parameters(r.x, n) * std::pow(det0, 1.0 / n);
  } catch (const solvers::NloptError&) {
  }
  return best;
}

ImproveResult improve_quadratic(const Eigen::MatrixXd& P0, const Eigen::VectorXd& center,
                                const std::vector<LyapunovSample>& samples,
                                const std::vector<Eigen::MatrixXd>& linearisations,
                                const ImproveOptions& options) {
  const int n = int(P0.rows());
  const double det0 = P0.determinant();
  const Eigen::MatrixXd P0n = P0 / std::pow(det0, 1.0 / n);
  auto objective = [&](const Eigen::MatrixXd& P) {
    // -log volume (det P = 1): -(n/2) log c.
    const double c = sampled_level(P, center, samples, options.floor);
    if (!std::isfinite(c) || c <= 0.0) return 1e6;
    double penalty = 0.0;
    const double rate = decay_rate(P, linearisations);
    if (rate > options.rate_bound) penalty = 1e3 * (1.0 + rate - options.rate_bound);
    return -0.5 * n * std::log(c) + penalty;
  };
  std::vector<double> q = to_parameters(P0n);
  const int dim = int(q.size());
  solvers::NloptProblem np;
  for (int i = 0; i < dim; ++i) np.lower.push_back(q[i] - 6.0), np.upper.push_back(q[i] + 6.0);
  np.function = [&](const std::vector<double>& x, bool, solvers::NloptEvaluation& out) {
    out.f = objective(from_parameters(x, n));
  };
  solvers::NloptOptions no;
  no.algorithm = nlopt::LN_SBPLX;
  no.max_evaluations = options.max_evaluations;
  no.seed = options.seed;
  no.initial_step.assign(dim, 0.3);
  const double f0 = objective(P0n);
  ImproveResult out;
  out.P = P0;
  out.level_estimate = sampled_level(P0, center, samples, options.floor);
  try {
    const solvers::NloptResult r = solvers::minimise(np, q, no);
    if (r.feasible && r.f < f0) {
      const Eigen::MatrixXd Pn = from_parameters(r.x, n);
      out.P = Pn * std::pow(det0, 1.0 / n);
      out.volume_gain = std::exp(f0 - r.f);
      out.level_estimate = sampled_level(out.P, center, samples, options.floor);
    }
  } catch (const solvers::NloptError&) {
  }
  return out;
}

}  // namespace slvs::inline verify
