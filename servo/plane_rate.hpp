// The full-pose plant's rate of the true plane (laser tasks on a planar surface): the reference
// the reduced planar loop's f(x) is compared with (the checker's samples, the certifier's
// counterexamples).
#pragma once

#include <Eigen/Core>

#include <slvs/servo/servo_system.hpp>

namespace slvs::inline servo {

struct FullPosePlaneRate {
  Evaluation evaluation;  // evaluate_pose at the pose whose true plane is x (hard image border)
  // dx/dt, x = (alpha, beta, gamma) the true plane in the camera frame; only when
  // evaluation.valid.
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
};

// At the camera pose whose true plane is x (pose_for_plane), the screw the controller applies
// there (evaluate_pose, the simulator's own code), and dx/dt by a central difference of the plane
// seen after moving the camera by exp(+-h v_applied), as the full-pose plant moves it.
// Error: h^2 |x'''| / 6 + 2^-52 |x| / h, about 1e-11 at h = 1e-5 s for rates and third
// derivatives of order 1. Throws ServoError when no pose has the plane x (pose_for_plane).
FullPosePlaneRate full_pose_plane_rate(const ServoSystem& system, const Eigen::Vector3d& x,
                                       double h = 1e-5);

}  // namespace slvs::inline servo
