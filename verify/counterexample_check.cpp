#include <slvs/verify/counterexample_check.hpp>

#include <cmath>
#include <exception>
#include <sstream>

#include <slvs/servo/plane_rate.hpp>
#include <slvs/verify/interval_servo.hpp>

namespace slvs::inline verify {
namespace {

std::string number(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

}  // namespace

CounterexampleCheck check_counterexample_full_pose(const ServoIntervalModel& model,
                                                   const ServoCandidate& candidate,
                                                   const Counterexample& c) {
  CounterexampleCheck out;
  try {
    const ServoSystem sys =
        build_servo_system(model.scenario_with(c.z.tail(model.parameter_count())));
    const Eigen::Vector3d x = c.z.head<3>(), d = x - candidate.center;
    auto V = [&](const Eigen::Vector3d& dx) { return dx.dot(candidate.P * dx); };
    // The falsification stops where the margin or dV/dt crosses 0: step just past it along the
    // ray from x*, t = 0, 1e-7, 4e-7, ..., 4^kPushes 1e-7.
    constexpr int kPushes = 10;
    const double rate_error = 1e-7;  // per component of f, relative to 1 + |f| (as the checker)
    for (int k = -1; k <= kPushes; ++k) {
      const double t = k < 0 ? 0.0 : 1e-7 * std::pow(4.0, k);
      const Eigen::Vector3d dk = (1.0 + t) * d;
      const FullPosePlaneRate r = full_pose_plane_rate(sys, candidate.center + dk);
      out.V = V(dk);
      if (!r.evaluation.valid) {
        out.confirmed = true;
        out.detail = "the full-pose simulator loses a spot (" + r.evaluation.invalid_reason +
                     ") at V = " + number(out.V);
        return out;
      }
      if (c.kind == CounterexampleKind::kDecrease) {
        const Eigen::Vector3d g = 2.0 * (candidate.P * dk);
        out.Vdot = g.dot(r.f);
        const double error = rate_error * (1.0 + r.f.cwiseAbs().maxCoeff()) * g.cwiseAbs().sum();
        if (out.Vdot > error) {
          out.confirmed = true;
          out.detail =
              "the full-pose plant's dV/dt = " + number(out.Vdot) + " > 0 at V = " + number(out.V);
          return out;
        }
      }
    }
    out.detail =
        c.kind == CounterexampleKind::kValidity
            ? "the full-pose simulator keeps every spot up to V = " + number(out.V)
            : "the full-pose plant's dV/dt is not above its error up to V = " + number(out.V) +
                  " (last " + number(out.Vdot) + ")";
  } catch (const std::exception& e) {
    out.confirmed = false;
    out.detail = std::string("not checked: ") + e.what();
  }
  return out;
}

}  // namespace slvs::inline verify
