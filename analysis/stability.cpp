#include <slvs/analysis/stability.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <unsupported/Eigen/AutoDiff>

#include <slvs/servo/closed_loop.hpp>

namespace slvs::inline analysis {
namespace {

using Dual3 = Eigen::AutoDiffScalar<Eigen::Vector3d>;

std::vector<std::complex<double>> sorted_eigenvalues(const Eigen::MatrixXd& M) {
  Eigen::EigenSolver<Eigen::MatrixXd> solver(M, false);
  std::vector<std::complex<double>> ev(solver.eigenvalues().data(),
                                       solver.eigenvalues().data() + M.rows());
  std::sort(ev.begin(), ev.end(), [](const auto& a, const auto& b) {
    return a.real() != b.real() ? a.real() > b.real() : a.imag() > b.imag();
  });
  return ev;
}

Eigen::MatrixXd controlled_columns(const ServoSystem& sys, const MatX6<double>& L) {
  return sys.plane_dof_only ? restrict_to_plane_dof<double>(L) : Eigen::MatrixXd(L);
}

Eigen::MatrixXd controlled_block(const ServoSystem& sys, const Eigen::MatrixXd& J6) {
  if (!sys.plane_dof_only) return J6;
  Eigen::Matrix3d J;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) J(i, j) = J6(kPlaneDofIndex[i], kPlaneDofIndex[j]);
  return J;
}

}  // namespace

StabilityResult local_stability(const ServoSystem& sys, const EquilibriumResult& eq,
                                const StabilityOptions& opt) {
  StabilityResult r;
  if (!eq.found) {
    r.verdict = StabilityVerdict::kNoEquilibrium;
    return r;
  }
  const bool planar = sys.surface_is_plane && !sys.object_task;
  const double h = opt.fd_step;
  if (planar) {
    r.model = StabilityModel::kPlanar;
    const Eigen::Vector3d x(eq.plane.alpha, eq.plane.beta, eq.plane.gamma);
    Vec3<Dual3> xd;
    for (int i = 0; i < 3; ++i) xd(i) = Dual3(x(i), 3, i);
    const Vec3<Dual3> f = planar_closed_loop_rate<Dual3>(sys, xd);
    Eigen::Matrix3d J, J_fd;
    for (int i = 0; i < 3; ++i) J.row(i) = f(i).derivatives().transpose();
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d(j) = h;
      J_fd.col(j) = (planar_closed_loop_rate<double>(sys, Eigen::Vector3d(x + d)) -
                     planar_closed_loop_rate<double>(sys, Eigen::Vector3d(x - d))) /
                    (2 * h);
    }
    r.jacobian = J;
    r.jacobian_check_error = (J - J_fd).cwiseAbs().maxCoeff();
  } else {
    r.model = StabilityModel::kFullPose;
    Eigen::MatrixXd J6(6, 6);
    for (int j = 0; j < 6; ++j) {
      Vec6<double> d = Vec6<double>::Zero();
      d(j) = h;
      const Evaluation plus = evaluate_pose(sys, eq.pose * se3_exp<double>(d));
      const Evaluation minus = evaluate_pose(sys, eq.pose * se3_exp<double>(Vec6<double>(-d)));
      if (!plus.valid || !minus.valid) {
        r.verdict = StabilityVerdict::kNoEquilibrium;
        return r;
      }
      J6.col(j) = (plus.v_applied - minus.v_applied) / (2 * h);
    }
    r.jacobian = controlled_block(sys, J6);
  }
  r.eigenvalues = sorted_eigenvalues(r.jacobian);
  r.max_real_part = r.eigenvalues.front().real();
  double scale = 1.0;
  for (const auto& e : r.eigenvalues) scale = std::max(scale, std::abs(e));
  r.verdict = r.max_real_part < -opt.margin * scale  ? StabilityVerdict::kStable
              : r.max_real_part > opt.margin * scale ? StabilityVerdict::kUnstable
                                                     : StabilityVerdict::kMarginal;

  // L_hat^+ L_cmd on the controlled DOF at the equilibrium.
  const Evaluation ev = evaluate_pose(sys, eq.pose);
  if (ev.valid) {
    MatX6<double> L_cmd = ev.L;
    L_cmd.leftCols<3>() = ev.L.leftCols<3>() * sys.hand_eye;
    L_cmd.rightCols<3>() = ev.L.rightCols<3>() * sys.hand_eye;
    const Eigen::MatrixXd Lh = controlled_columns(sys, ev.L_hat);
    const Eigen::MatrixXd Lc = controlled_columns(sys, L_cmd);
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(Lh);
    cod.setThreshold(1e-10);
    const Eigen::MatrixXd M = cod.pseudoInverse() * Lc;
    r.interaction_eigenvalues = sorted_eigenvalues(M);
    r.min_interaction_real_part = r.interaction_eigenvalues.back().real();
  }
  return r;
}

}  // namespace slvs::inline analysis
