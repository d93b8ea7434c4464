// The servo loop's candidate P by semidefinite programming (servo_lyapunov_shape.hpp).
#include <slvs/verify/servo_lyapunov_shape.hpp>

#include <cmath>
#include <random>

#include <slvs/servo/servo_system.hpp>
#include <slvs/verify/lyapunov_sdp.hpp>

namespace slvs::inline verify {
namespace {

// n points of a Fibonacci lattice on the unit sphere (deterministic, nearly uniform).
std::vector<Eigen::Vector3d> sphere_directions(int n) {
  std::vector<Eigen::Vector3d> out;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(1.0 - z * z);
    out.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return out;
}

// The parameters sampled: the centre, the corners (at most 16) and 4 seeded random points.
std::vector<Eigen::VectorXd> parameter_samples(const Box& box, unsigned seed) {
  const int m = box.dim();
  std::vector<Eigen::VectorXd> out{box.mid()};
  const int corners = m <= 4 ? (1 << m) : 16;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < corners; ++k) {
    Eigen::VectorXd p(m);
    for (int j = 0; j < m; ++j)
      p(j) =
          m <= 4 ? ((k >> j & 1) ? box.hi(j) : box.lo(j)) : (u(rng) < 0.5 ? box.lo(j) : box.hi(j));
    out.push_back(p);
  }
  for (int k = 0; k < 4; ++k) {
    Eigen::VectorXd p(m);
    for (int j = 0; j < m; ++j) p(j) = box.lo(j) + u(rng) * (box.hi(j) - box.lo(j));
    out.push_back(p);
  }
  return out;
}

// The first t in (0, t_max] at which fails(t) holds (30 bisection steps after a scan of 48),
// or +inf.
template <class Fails>
double first_failure(double t_max, const Fails& fails) {
  constexpr int kScan = 48;
  double ok = 0.0;
  for (int i = 1; i <= kScan; ++i) {
    const double t = t_max * i / kScan;
    if (!fails(t)) {
      ok = t;
      continue;
    }
    double bad = t;
    for (int k = 0; k < 30; ++k) {
      const double mid = 0.5 * (ok + bad);
      (fails(mid) ? bad : ok) = mid;
    }
    return bad;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace

ServoShapeResult servo_sdp_P(const std::vector<Eigen::MatrixXd>& linearisations) {
  const MaxDecayResult d = max_common_decay(linearisations);
  if (!d.feasible)
    throw ServoError(
        "controller: the linearisations over the parameter box have no common "
        "Lyapunov function (" +
        d.detail + ")");
  ServoShapeResult out;
  out.P = d.P;
  out.mu = out.mu_max = d.mu;
  out.sdps = d.sdps;
  out.detail = "largest common decay rate " + std::to_string(d.mu);
  return out;
}

ServoShapeResult servo_shape_P(const ServoIntervalModel& model, const Box& parameters,
                               const std::vector<Eigen::MatrixXd>& linearisations,
                               const Box& search, const ServoShapeOptions& options) {
  ServoShapeResult out = servo_sdp_P(linearisations);
  out.mu = options.mu_fraction * out.mu_max;
  const Eigen::Vector3d xd = model.desired_plane();
  const Eigen::Vector3d radii =
      (xd - search.lo.head(3)).cwiseMin(search.hi.head(3) - xd).cwiseMax(1e-12);
  const std::vector<Eigen::VectorXd> ps = parameter_samples(parameters, options.seed);
  std::vector<Eigen::Vector3d> rays;
  for (const Eigen::Vector3d& u : sphere_directions(options.rays)) {
    rays.push_back(u.cwiseProduct(radii));  // t = 1 reaches the search box's inscribed ellipsoid
  }
  auto invalid = [&](const Eigen::Vector3d& x, const Eigen::VectorXd& p) {
    const ServoPoint pt = model.evaluate(x, p);
    return !pt.defined || !(pt.margin > 0.0);
  };
  // Per ray, the smallest t over the parameters where the loop is invalid: P-independent.
  std::vector<double> t_invalid(rays.size(), std::numeric_limits<double>::infinity());
  for (std::size_t r = 0; r < rays.size(); ++r)
    for (const Eigen::VectorXd& p : ps)
      t_invalid[r] = std::min(
          t_invalid[r], first_failure(std::min(1.0, t_invalid[r]),
                                      [&](double t) { return invalid(xd + t * rays[r], p); }));

  LyapunovShapeProblem problem;
  problem.mu = out.mu;
  problem.box_radii = radii;
  for (const Eigen::MatrixXd& A : linearisations) problem.linearisations.push_back(A);
  // Round 0: the invalid points only. Each later round adds, per ray, the first point where
  // dV/dt >= 0 for the last shape's P (before the loop fails there), while the last shape holds
  // such a point inside {V < 1}.
  std::vector<double> t_excluded = t_invalid;
  for (int round = 0; round < std::max(1, options.rounds); ++round) {
    problem.excluded_points.clear();
    for (std::size_t r = 0; r < rays.size(); ++r)
      if (std::isfinite(t_excluded[r])) problem.excluded_points.push_back(t_excluded[r] * rays[r]);
    const LyapunovShapeResult s = lyapunov_shape(problem);
    out.sdps += s.sdps;
    if (!s.feasible) {
      out.detail = "shape SDP infeasible (" + s.detail + "); the largest common decay P kept";
      return out;
    }
    const Eigen::Matrix3d P = s.P;
    out.P = P;
    out.excluded = int(problem.excluded_points.size());
    out.detail = "largest {V <= 1} with decay " + std::to_string(out.mu) + " (of " +
                 std::to_string(out.mu_max) + "), " + std::to_string(out.excluded) +
                 " excluded points, " + std::to_string(round + 1) + " rounds";
    bool inside = false;
    for (std::size_t r = 0; r < rays.size(); ++r)
      for (const Eigen::VectorXd& p : ps) {
        const double t = first_failure(std::min(1.0, t_excluded[r]), [&](double s) {
          const Eigen::Vector3d d = s * rays[r];
          const ServoPoint pt = model.evaluate(xd + d, p);
          return pt.defined && !(d.dot(P * pt.f) < 0.0);
        });
        if (t < t_excluded[r]) {
          t_excluded[r] = t;
          const Eigen::Vector3d d = t * rays[r];
          inside = inside || d.dot(P * d) < 1.0;
        }
      }
    if (!inside) break;
  }
  return out;
}

}  // namespace slvs::inline verify
