// The certifier's falsification (certify_search.hpp): sampling, then local searches for the
// smallest V at which dV/dt >= 0 or the loop is invalid. Compiled with -frounding-math.
#include <algorithm>

#include <slvs/solvers/nlopt_problem.hpp>
#include <slvs/verify/certify_search.hpp>

namespace slvs::inline verify::certify_detail {

std::optional<Counterexample> Falsifier::local_search(const Eigen::VectorXd& z0, bool decrease,
                                                      long evaluations) {
  solvers::NloptProblem np;
  const int D = domain.dim();
  np.lower.assign(domain.lo.data(), domain.lo.data() + D);
  np.upper.assign(domain.hi.data(), domain.hi.data() + D);
  np.constraints = decrease ? 2 : 1;
  np.function = [&](const std::vector<double>& x, bool, solvers::NloptEvaluation& out) {
    const Eigen::VectorXd z = Eigen::Map<const Eigen::VectorXd>(x.data(), D);
    ++points_evaluated;
    const CertificationProblem::Point pt = problem.point(z);
    out.f = pt.V;
    if (decrease) {
      // dV/dt >= 0 (scaled by V so that the constraint is of the order of the objective).
      out.c[0] = pt.defined ? -pt.Vdot : 1.0;
      out.c[1] = floor - pt.V;
    } else {
      out.c[0] = pt.defined ? pt.margin : -1.0;
    }
  };
  np.feasibility_tolerance = 0.0;
  solvers::NloptOptions no;
  no.algorithm = nlopt::LN_COBYLA;
  no.max_evaluations = evaluations;
  std::vector<double> step(D);
  for (int i = 0; i < D; ++i) step[i] = 0.05 * (domain.hi(i) - domain.lo(i));
  no.initial_step = step;
  Eigen::VectorXd z = z0;
  for (int i = 0; i < D; ++i) z(i) = std::clamp(z(i), domain.lo(i), domain.hi(i));
  solvers::NloptResult r;
  try {
    r = solvers::minimise(np, std::vector<double>(z.data(), z.data() + D), no);
  } catch (const solvers::NloptError&) {
    return std::nullopt;
  }
  if (!r.feasible) return std::nullopt;
  Counterexample c;
  c.kind = decrease ? CounterexampleKind::kDecrease : CounterexampleKind::kValidity;
  c.z = Eigen::Map<const Eigen::VectorXd>(r.x.data(), D);
  const CertificationProblem::Point pt = problem.point(c.z);
  c.V = pt.V, c.Vdot = pt.Vdot, c.margin = pt.margin;
  // Re-check (COBYLA may end outside).
  if (decrease ? !(pt.defined && pt.Vdot >= 0.0 && pt.V >= floor) : (pt.defined && pt.margin > 0.0))
    return std::nullopt;
  return c;
}

void Falsifier::run(std::optional<Counterexample>& best_decrease,
                    std::optional<Counterexample>& best_validity) {
  struct Sample {
    Eigen::VectorXd z;
    CertificationProblem::Point pt;
  };
  std::vector<Sample> samples;
  double vmax = 0.0;
  for (int k = 0; k < opt.falsification_samples; ++k) {
    Sample s{random_point(), {}};
    s.pt = problem.point(s.z);
    if (s.pt.defined) vmax = std::max(vmax, s.pt.V);
    samples.push_back(std::move(s));
  }
  floor = opt.falsification_floor * std::max(vmax, 1e-300);
  auto consider = [](std::optional<Counterexample>& best, const std::optional<Counterexample>& c) {
    if (c && (!best || c->V < best->V)) best = c;
  };
  // Seeds: the samples already counterexamples with the smallest V, then the "most nearly"
  // counterexamples (largest dV/dt / V, smallest margin / V).
  auto seeds = [&](auto badness) {
    std::vector<std::pair<double, int>> order;
    for (int i = 0; i < int(samples.size()); ++i) order.push_back({badness(samples[i]), i});
    std::sort(order.begin(), order.end());
    std::vector<Eigen::VectorXd> out;
    for (int i = 0; i < std::min<int>(opt.falsification_starts, int(order.size())); ++i)
      out.push_back(samples[order[i].second].z);
    return out;
  };
  const auto dec_seeds = seeds([&](const Sample& s) {
    if (!s.pt.defined) return kInf;
    if (s.pt.V < floor) return kInf;
    if (s.pt.Vdot >= 0.0) return -1e300 + s.pt.V;  // already counterexamples: smallest V first
    return -s.pt.Vdot / std::max(s.pt.V, 1e-300);
  });
  for (const auto& z : dec_seeds)
    consider(best_decrease, local_search(z, true, opt.falsification_evaluations));
  const auto val_seeds = seeds([&](const Sample& s) {
    if (!s.pt.defined || s.pt.margin <= 0.0) return -1e300 + (s.pt.defined ? s.pt.V : 0.0);
    return s.pt.margin * (1.0 + s.pt.V);
  });
  for (const auto& z : val_seeds)
    consider(best_validity, local_search(z, false, opt.falsification_evaluations));
}

}  // namespace slvs::inline verify::certify_detail
