// The plane in the camera frame and how it moves (docs/math.md sections 4 and 8).
//   Normal form  n . P + D = 0 (|n| = 1):  dn/dt = n x W,  dD/dt = n . V.
//   Depth form   Z = alpha X + beta Y + gamma, alpha = -A/C, beta = -B/C, gamma = -D/C
//   with n = (A, B, C), C != 0. d(alpha, beta, gamma)/dt = L_abg v with the polynomial
//   matrix below, which makes the planar closed loop a rational ODE in three states.
#pragma once

#include <cmath>

#include <slvs/model/surface.hpp>

namespace slvs::inline model {

template <class S>
struct PlaneDepth {
  S alpha = S(0), beta = S(0), gamma = S(1);
};

template <class S>
PlaneDepth<S> plane_depth_form(const Plane<S>& plane) {
  const S C = plane.n.z();
  return {-plane.n.x() / C, -plane.n.y() / C, -plane.d / C};
}

// Normal form of Z = alpha X + beta Y + gamma: n = k (alpha, beta, -1), D = k gamma,
// k = 1 / sqrt(alpha^2 + beta^2 + 1) (n points towards the camera when gamma > 0).
template <class S>
Plane<S> plane_normal_form(const PlaneDepth<S>& p) {
  using std::sqrt;
  const S k = S(1) / sqrt(p.alpha * p.alpha + p.beta * p.beta + S(1));
  return {Vec3<S>(p.alpha * k, p.beta * k, -k), p.gamma * k};
}

template <class S>
Eigen::Matrix<S, 3, 6> plane_depth_interaction(const PlaneDepth<S>& p) {
  const S a = p.alpha, b = p.beta, g = p.gamma;
  const S z(0), one(1);
  Eigen::Matrix<S, 3, 6> L;
  L << z, z, z, -a * b, one + a * a, b,    //
      z, z, z, -(one + b * b), a * b, -a,  //
      a, b, -one, -b * g, a * g, z;
  return L;
}

// Normal-form rates: dn/dt = n x W, dD/dt = n . V.
template <class S>
Plane<S> plane_normal_rate(const Plane<S>& plane, const Vec6<S>& v) {
  return {plane.n.cross(Vec3<S>(v.template tail<3>())), plane.n.dot(Vec3<S>(v.template head<3>()))};
}

}  // namespace slvs::inline model
