#include <slvs/analysis/equilibrium.hpp>

#include <Eigen/Geometry>
#include <unsupported/Eigen/AutoDiff>

#include <slvs/servo/closed_loop.hpp>
#include <slvs/servo/simulate.hpp>

namespace slvs::inline analysis {
namespace {

using Dual3 = Eigen::AutoDiffScalar<Eigen::Vector3d>;

// dx/dt of the planar loop and its Jacobian (forward-mode autodiff through the model).
Eigen::Vector3d planar_rate_and_jacobian(const ServoSystem& sys, const Eigen::Vector3d& x,
                                         Eigen::Matrix3d& J) {
  Vec3<Dual3> xd;
  for (int i = 0; i < 3; ++i) xd(i) = Dual3(x(i), 3, i);
  const Vec3<Dual3> f = planar_closed_loop_rate<Dual3>(sys, xd);
  Eigen::Vector3d value;
  for (int i = 0; i < 3; ++i) {
    value(i) = f(i).value();
    J.row(i) = f(i).derivatives().transpose();
  }
  return value;
}

Eigen::VectorXd controlled(const ServoSystem& sys, const Vec6<double>& v) {
  if (!sys.plane_dof_only) return v;
  return Eigen::Vector3d(v(2), v(3), v(4));
}

Vec6<double> embed(const ServoSystem& sys, const Eigen::VectorXd& xi) {
  if (!sys.plane_dof_only) return xi;
  Vec6<double> v = Vec6<double>::Zero();
  for (int j = 0; j < 3; ++j) v(kPlaneDofIndex[j]) = xi(j);
  return v;
}

void describe(const ServoSystem& sys, const Evaluation& ev, const EquilibriumOptions& opt,
              EquilibriumResult& r) {
  r.screw_norm = controlled(sys, ev.v_command).norm();
  r.error_norm = ev.e.norm();
  r.kind =
      r.error_norm < opt.cancel_tolerance ? EquilibriumKind::kConverged : EquilibriumKind::kStalled;
  r.tilt_deg = ev.tilt_deg;
  r.depth = ev.depth;
  r.tilt_error_deg = ev.tilt_deg;
  r.depth_error = ev.depth - sys.scenario.task.desired_depth;
  r.found = true;
}

bool planar_newton(const ServoSystem& sys, Eigen::Vector3d x, const EquilibriumOptions& opt,
                   EquilibriumResult& r) {
  Eigen::Matrix3d J;
  for (int it = 0; it < opt.max_iterations; ++it) {
    if (!evaluate_plane(sys, {x(0), x(1), x(2)}).valid) return false;
    const Eigen::Vector3d f = planar_rate_and_jacobian(sys, x, J);
    if (!f.allFinite() || !J.allFinite()) return false;
    const Eigen::Vector3d step = J.fullPivLu().solve(-f);
    // Backtracking on |f| keeps the iterate where the spots are valid.
    double t = 1.0;
    Eigen::Vector3d next = x + step;
    bool accepted = false;
    for (int k = 0; k < 30 && !accepted; ++k) {
      if (k > 0) t *= 0.5, next = x + t * step;
      if (!evaluate_plane(sys, {next(0), next(1), next(2)}).valid) continue;
      Eigen::Matrix3d Jn;
      const Eigen::Vector3d fn = planar_rate_and_jacobian(sys, next, Jn);
      accepted = fn.allFinite() && fn.norm() < (1.0 - 1e-4 * t) * f.norm() + 1e-300;
    }
    r.iterations = it + 1;
    // A failed line search is not convergence (it is where Newton drifts, e.g. towards a plane
    // at infinity): stop. A root needs a small screw, or a small full Newton step at a nearly
    // vanishing screw (the screw's rounding floor).
    if (!accepted) return false;
    const bool small_step = t == 1.0 && (next - x).norm() < opt.tolerance * std::max(1.0, x.norm());
    x = next;
    const Evaluation ev = evaluate_plane(sys, {x(0), x(1), x(2)});
    if (!ev.valid) return false;
    const double screw = controlled(sys, ev.v_command).norm();
    if (screw < opt.tolerance || (small_step && screw < 1e3 * opt.tolerance)) {
      r.plane = {x(0), x(1), x(2)};
      r.method = EquilibriumMethod::kPlanarNewton;
      describe(sys, ev, opt, r);
      r.pose = pose_seeing_plane(sys, r.plane);
      r.full_pose_screw_norm = controlled(sys, evaluate_pose(sys, r.pose).v_command).norm();
      return true;
    }
  }
  return false;
}

bool pose_newton(const ServoSystem& sys, const Pose<double>& start, const EquilibriumOptions& opt,
                 EquilibriumResult& r) {
  const int k = sys.plane_dof_only ? 3 : 6;
  Pose<double> pose = start;
  auto screw = [&](const Pose<double>& p, bool& ok) {
    const Evaluation ev = evaluate_pose(sys, p);
    ok = ev.valid;
    return ok ? controlled(sys, ev.v_command) : Eigen::VectorXd(Eigen::VectorXd::Zero(k));
  };
  for (int it = 0; it < opt.max_iterations; ++it) {
    bool ok = false;
    const Eigen::VectorXd f = screw(pose, ok);
    if (!ok) return false;
    Eigen::MatrixXd J(k, k);
    const double h = 1e-6;
    for (int j = 0; j < k; ++j) {
      Eigen::VectorXd d = Eigen::VectorXd::Zero(k);
      d(j) = h;
      bool ok_p = false, ok_m = false;
      const Eigen::VectorXd fp = screw(pose * se3_exp<double>(embed(sys, d)), ok_p);
      const Eigen::VectorXd fm = screw(pose * se3_exp<double>(embed(sys, -d)), ok_m);
      if (!ok_p || !ok_m) return false;
      J.col(j) = (fp - fm) / (2 * h);
    }
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(J);
    cod.setThreshold(1e-9);
    const Eigen::VectorXd step = cod.solve(-f);
    double t = 1.0;
    Pose<double> next = pose * se3_exp<double>(embed(sys, step));
    bool accepted = false;
    for (int b = 0; b < 30; ++b) {
      bool ok_n = false;
      const Eigen::VectorXd fn = screw(next, ok_n);
      if (ok_n && fn.norm() < (1.0 - 1e-4 * t) * f.norm() + 1e-300) {
        accepted = true;
        break;
      }
      t *= 0.5;
      next = pose * se3_exp<double>(embed(sys, Eigen::VectorXd(t * step)));
    }
    r.iterations = it + 1;
    // As in planar_newton: a failed line search stops, unless the screw is already at its
    // floor (higher here: the Jacobian is by finite differences), where the pose is the root.
    const bool at_floor = f.norm() < 1e3 * opt.tolerance;
    if (!accepted && !at_floor) return false;
    if (accepted) pose = next;
    const bool small_step = accepted && t == 1.0 && step.norm() < opt.tolerance;
    const Evaluation ev = evaluate_pose(sys, pose);
    if (!ev.valid) return false;
    const double screw_norm = controlled(sys, ev.v_command).norm();
    if (screw_norm < opt.tolerance || ((small_step || !accepted) && at_floor)) {
      r.pose = pose;
      r.method = EquilibriumMethod::kPoseNewton;
      describe(sys, ev, opt, r);
      if (sys.surface_is_plane) r.plane = plane_in_camera(sys, pose);
      r.full_pose_screw_norm = r.screw_norm;
      return true;
    }
  }
  return false;
}

}  // namespace

Pose<double> pose_seeing_plane(const ServoSystem& sys, const PlaneDepth<double>& plane) {
  const auto* world = std::get_if<Plane<double>>(&sys.surface_world);
  if (!world) throw ServoError("surface.type: pose_seeing_plane needs a plane");
  const Plane<double> in_camera = plane_normal_form(plane);
  const Pose<double>& desired = sys.desired_pose;
  Eigen::Vector3d n_w = world->n;
  double d_w = world->d;
  if ((desired.R.transpose() * n_w).z() > 0) n_w = -n_w, d_w = -d_w;  // towards the camera
  const Eigen::Vector3d n_desired = desired.R.transpose() * n_w;
  const Eigen::Matrix3d Q =
      Eigen::Quaterniond::FromTwoVectors(in_camera.n, n_desired).toRotationMatrix();
  Pose<double> pose;
  pose.R = desired.R * Q;
  pose.p = desired.p + n_w * ((in_camera.d - d_w) - n_w.dot(desired.p));
  return pose;
}

namespace {

EquilibriumResult newton_from(const ServoSystem& sys, const SimulationSummary* simulated,
                              const EquilibriumOptions& opt) {
  EquilibriumResult r;
  r.kind = EquilibriumKind::kNotFound;
  const bool planar = sys.surface_is_plane && !sys.object_task;
  std::vector<Pose<double>> starts;
  if (simulated != nullptr) {
    // Where the loop actually goes (full pose: it also gives a start pose for planar Newton).
    const SimulationSummary& end = *simulated;
    if ((end.reason == StopReason::kConverged || end.reason == StopReason::kTimeLimit) &&
        end.final_position && end.final_rotation_deg)
      starts.push_back(
          pose_from_position_rotation_deg<double>(*end.final_position, *end.final_rotation_deg));
  }
  starts.push_back(sys.desired_pose);
  for (const Pose<double>& start : starts) {
    const bool ok = planar ? [&] {
      const PlaneDepth<double> p = plane_in_camera(sys, start);
      return planar_newton(sys, Eigen::Vector3d(p.alpha, p.beta, p.gamma), opt, r);
    }()
                           : pose_newton(sys, start, opt, r);
    if (ok) return r;
  }
  r.detail = "Newton did not converge from the simulated end pose nor from the desired pose";
  return r;
}

}  // namespace

EquilibriumResult find_equilibrium(const ServoSystem& sys, const EquilibriumOptions& opt) {
  if (!opt.start_from_simulation) return newton_from(sys, nullptr, opt);
  const SimulationSummary end = simulate(sys, {PlantKind::kFullPose, false}).summary;
  return newton_from(sys, &end, opt);
}

EquilibriumResult find_equilibrium(const ServoSystem& sys, const SimulationSummary& simulated,
                                   const EquilibriumOptions& opt) {
  return newton_from(sys, opt.start_from_simulation ? &simulated : nullptr, opt);
}

}  // namespace slvs::inline analysis
