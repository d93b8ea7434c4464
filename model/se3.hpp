// Rigid motions. Rotation vectors w (axis * angle, radians) map to SO(3) by Rodrigues' formula;
// twists (V, W) (linear, angular, expressed in the moving frame) map to SE(3) by the exponential.
// A pose is world-from-camera: P_world = R * P_camera + p.
#pragma once

#include <cmath>

#include <slvs/model/types.hpp>

namespace slvs::inline model {

template <class S>
Mat3<S> skew(const Vec3<S>& w) {
  Mat3<S> m;
  m << S(0), -w.z(), w.y(), w.z(), S(0), -w.x(), -w.y(), w.x(), S(0);
  return m;
}

// exp([w]x) = I + sin(t)/t [w]x + (1 - cos(t))/t^2 [w]x^2, t = |w| (series near 0).
template <class S>
Mat3<S> so3_exp(const Vec3<S>& w) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const S t2 = w.squaredNorm();
  const Mat3<S> K = skew(w);
  S a, b;
  if (t2 < S(1e-16)) {
    a = S(1) - t2 / S(6);
    b = S(0.5) - t2 / S(24);
  } else {
    const S t = sqrt(t2);
    a = sin(t) / t;
    b = (S(1) - cos(t)) / t2;
  }
  return Mat3<S>::Identity() + a * K + b * K * K;
}

// Rotation vector of R, angle in [0, pi].
template <class S>
Vec3<S> so3_log(const Mat3<S>& R) {
  using std::acos;
  using std::atan2;
  using std::sqrt;
  const S c = (R.trace() - S(1)) / S(2);
  const Vec3<S> v(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  const S s = v.norm() / S(2);
  const S t = atan2(s, c);
  if (t < S(1e-8)) return v / S(2);
  if (s > S(1e-7)) return v * (t / (S(2) * s));
  // Angle close to pi: axis from the symmetric part.
  Mat3<S> B = (R + Mat3<S>::Identity()) / S(2);
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (B(i, i) > B(k, k)) k = i;
  Vec3<S> axis = B.col(k) / sqrt(B(k, k));
  if (axis.dot(v) < S(0)) axis = -axis;
  return axis * t;
}

template <class S>
struct Pose {
  Mat3<S> R = Mat3<S>::Identity();
  Vec3<S> p = Vec3<S>::Zero();

  Vec3<S> transform(const Vec3<S>& x) const { return R * x + p; }
  Pose inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
  Pose operator*(const Pose& o) const { return {R * o.R, R * o.p + p}; }
  template <class T>
  Pose<T> cast() const {
    return {R.template cast<T>(), p.template cast<T>()};
  }
};

template <class S>
Pose<S> pose_from_position_rotation_deg(const Vec3<S>& position, const Vec3<S>& rotation_deg) {
  return {so3_exp<S>(rotation_deg * S(kDegToRad)), position};
}

// exp of the twist xi = (V, W): the motion of a frame moving at constant body screw for unit time.
template <class S>
Pose<S> se3_exp(const Vec6<S>& xi) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const Vec3<S> V = xi.template head<3>();
  const Vec3<S> W = xi.template tail<3>();
  const S t2 = W.squaredNorm();
  const Mat3<S> K = skew(W);
  S b, c;  // J = I + b K + c K^2
  if (t2 < S(1e-16)) {
    b = S(0.5) - t2 / S(24);
    c = S(1) / S(6) - t2 / S(120);
  } else {
    const S t = sqrt(t2);
    b = (S(1) - cos(t)) / t2;
    c = (t - sin(t)) / (t2 * t);
  }
  const Mat3<S> J = Mat3<S>::Identity() + b * K + c * K * K;
  return {so3_exp(W), J * V};
}

// Rotation matrix from a unit quaternion (w, x, y, z); the input is normalised first.
template <class S>
Mat3<S> rotation_from_quaternion(S w, S x, S y, S z) {
  using std::sqrt;
  const S n = sqrt(w * w + x * x + y * y + z * z);
  w /= n, x /= n, y /= n, z /= n;
  Mat3<S> R;
  R << S(1) - S(2) * (y * y + z * z), S(2) * (x * y - w * z), S(2) * (x * z + w * y),
      S(2) * (x * y + w * z), S(1) - S(2) * (x * x + z * z), S(2) * (y * z - w * x),
      S(2) * (x * z - w * y), S(2) * (y * z + w * x), S(1) - S(2) * (x * x + y * y);
  return R;
}

}  // namespace slvs::inline model
