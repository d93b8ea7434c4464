// Control law v = -lambda L_hat^+ (s - s*) over the controlled degrees of freedom.
//   plane DOF: (Vz, Wx, Wy) = screw components (2, 3, 4); the others are zero;
//   all DOF:   the six components.
// The pseudo-inverse is the least-squares / minimum-norm one. For double it comes from a
// rank-revealing decomposition (complete orthogonal, threshold relative to the largest pivot);
// for other scalars from the normal equations, which needs L_hat restricted to the controlled
// DOF to have full column rank (plane DOF) or full row rank (all DOF).
#pragma once

#include <Eigen/Dense>
#include <type_traits>

#include <slvs/model/types.hpp>

namespace slvs::inline model {

inline constexpr int kPlaneDofIndex[3] = {2, 3, 4};

template <class S>
MatX<S> restrict_to_plane_dof(const MatX6<S>& L) {
  MatX<S> L3(L.rows(), 3);
  for (int j = 0; j < 3; ++j) L3.col(j) = L.col(kPlaneDofIndex[j]);
  return L3;
}

// L^+ e.
template <class S>
VecX<S> pseudo_inverse_apply(const MatX<S>& L, const VecX<S>& e) {
  if constexpr (std::is_same_v<S, double>) {
    Eigen::CompleteOrthogonalDecomposition<MatX<double>> cod(L);
    cod.setThreshold(1e-10);
    return cod.solve(e);
  } else {
    if (L.rows() >= L.cols()) {
      const MatX<S> M = L.transpose() * L;
      return M.inverse() * (L.transpose() * e);
    }
    const MatX<S> M = L * L.transpose();
    return L.transpose() * (M.inverse() * e);
  }
}

// v = -gain L_hat^+ e on the chosen DOF (screw order (Vx, Vy, Vz, Wx, Wy, Wz), camera frame).
template <class S>
Vec6<S> control_screw(const MatX6<S>& L_hat, const VecX<S>& e, bool plane_dof_only, S gain) {
  Vec6<S> v = Vec6<S>::Zero();
  if (plane_dof_only) {
    const VecX<S> v3 = pseudo_inverse_apply<S>(restrict_to_plane_dof<S>(L_hat), e);
    for (int j = 0; j < 3; ++j) v(kPlaneDofIndex[j]) = -gain * v3(j);
  } else {
    v = -gain * pseudo_inverse_apply<S>(MatX<S>(L_hat), e);
  }
  return v;
}

}  // namespace slvs::inline model
