// A projector: an inverse pinhole camera posed in the camera frame (docs/coded_light.md).
//
// Frames. The projector frame P has its origin at the projector's centre of projection, z along
// its optical axis (forwards), x towards increasing columns u_p, y towards increasing rows v_p (the
// camera's convention). camera_from_projector maps it into the camera frame C:
//   X_c = R X_p + p, so p is the projector centre in C and R's columns are its axes in C.
//
// Pixels. The lens is a PinholeCamera in projector pixels: a projector-frame point (X, Y, Z),
// Z > 0, has normalised x = (X/Z, Y/Z), distorted x_d = x (1 + k1 r^2 + k2 r^4), and projector
// coordinates (u_p, v_p) = (u0 + fx x_d, v0 + fy y_d). Projector pixel (i, j) covers
// [i, i + 1) x [j, j + 1) (centre (i + 0.5, j + 0.5)); u0 = width / 2 is the image centre.
//
// Templated over the scalar S (double, Eigen::AutoDiffScalar, intervals), like model/camera.hpp.
#pragma once

#include <Eigen/Geometry>
#include <Eigen/LU>  // PinholeCamera::normalised inverts 2x2 Jacobians
#include <cmath>

#include <slvs/model/camera.hpp>
#include <slvs/model/se3.hpp>
#include <slvs/model/types.hpp>

namespace slvs::inline coded {

// A ray in the camera frame: origin + mu * direction, |direction| = 1, mu > 0 in front.
template <class S>
struct Ray {
  Vec3<S> origin = Vec3<S>::Zero();
  Vec3<S> direction = Vec3<S>::UnitZ();

  Vec3<S> at(const S& mu) const { return origin + mu * direction; }
};

template <class S>
struct Projector {
  // Inverse pinhole, in projector pixels: fx, fy, u0, v0, k1, k2, width, height.
  PinholeCamera<S> lens{S(1000), S(1000), S(512), S(384), S(0), S(0), 1024, 768};
  Pose<S> camera_from_projector;  // X_c = R X_p + p

  template <class T>
  Projector<T> cast() const {
    return {lens.template cast<T>(), camera_from_projector.template cast<T>()};
  }

  // The projector centre in the camera frame.
  Vec3<S> centre() const { return camera_from_projector.p; }

  // X_p = R' (X_c - p).
  Vec3<S> to_projector(const Vec3<S>& X_c) const {
    return camera_from_projector.R.transpose() * (X_c - camera_from_projector.p);
  }
  Vec3<S> to_camera(const Vec3<S>& X_p) const { return camera_from_projector.transform(X_p); }

  // Z_p > 0: the point is in front of the projector (project() is meaningful).
  bool in_front(const Vec3<S>& X_c) const { return to_projector(X_c).z() > S(0); }

  // Projector coordinates (u_p, v_p) of a camera-frame point; requires Z_p > 0 (in_front).
  Vec2<S> project(const Vec3<S>& X_c) const {
    const Vec3<S> X_p = to_projector(X_c);
    return lens.pixel(Vec2<S>(X_p.x() / X_p.z(), X_p.y() / X_p.z()));
  }

  // 0 <= u_p < width and 0 <= v_p < height.
  bool in_image(const Vec2<S>& projector_px) const { return lens.in_image(projector_px); }

  // The light ray leaving the projector at (u_p, v_p), in the camera frame: origin the projector
  // centre, unit direction (distortion removed by PinholeCamera::normalised). project() of any
  // point at mu > 0 on it gives back (u_p, v_p).
  Ray<S> ray(const Vec2<S>& projector_px) const {
    const Vec2<S> x = lens.normalised(projector_px);
    const Vec3<S> d_p = Vec3<S>(x.x(), x.y(), S(1)).normalized();
    return {camera_from_projector.p, camera_from_projector.R * d_p};
  }
};

// The projector in the camera frame from both poses in one world frame (world-from-camera and
// world-from-projector): camera_from_projector = world_from_camera^-1 * world_from_projector.
template <class S>
Projector<S> projector_in_camera(const PinholeCamera<S>& lens, const Pose<S>& world_from_camera,
                                 const Pose<S>& world_from_projector) {
  return {lens, world_from_camera.inverse() * world_from_projector};
}

// A projector at `position` (camera frame) whose optical axis passes through `target`, its x
// axis as close to the camera's x as possible (target - position not along the camera's x).
template <class S>
Projector<S> aimed_projector(const PinholeCamera<S>& lens, const Vec3<S>& position,
                             const Vec3<S>& target) {
  const Vec3<S> z = (target - position).normalized();
  const Vec3<S> x = (Vec3<S>::UnitX() - z * z.x()).normalized();
  Pose<S> pose;
  pose.R.col(0) = x;
  pose.R.col(1) = z.cross(x);
  pose.R.col(2) = z;
  pose.p = position;
  return {lens, pose};
}

// The camera's ray through a camera pixel (distortion removed by PinholeCamera::normalised):
// origin the camera centre (0), unit direction, camera frame.
template <class S>
Ray<S> camera_ray(const PinholeCamera<S>& camera, const Vec2<S>& camera_px) {
  const Vec2<S> x = camera.normalised(camera_px);
  return {Vec3<S>::Zero(), Vec3<S>(x.x(), x.y(), S(1)).normalized()};
}

}  // namespace slvs::inline coded
