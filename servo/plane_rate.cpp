#include <slvs/servo/plane_rate.hpp>

#include <slvs/model/se3.hpp>

namespace slvs::inline servo {

FullPosePlaneRate full_pose_plane_rate(const ServoSystem& system, const Eigen::Vector3d& x,
                                       double h) {
  FullPosePlaneRate out;
  const Pose<double> pose = pose_for_plane(system, x);
  out.evaluation = evaluate_pose(system, pose, ImageBorder::kHard);
  if (!out.evaluation.valid) return out;
  auto plane_after = [&](double t) {
    const PlaneDepth<double> q =
        plane_in_camera(system, pose * se3_exp<double>(out.evaluation.v_applied * t));
    return Eigen::Vector3d(q.alpha, q.beta, q.gamma);
  };
  out.f = (plane_after(h) - plane_after(-h)) / (2.0 * h);
  return out;
}

}  // namespace slvs::inline servo
