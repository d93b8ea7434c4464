// Surfaces as implicit functions F(P) = 0 in some frame (world or camera).
//   Plane:   n . P + d = 0, |n| = 1.
//   Quadric: P' Q P + 2 q' P + q0 = 0, Q symmetric (sphere, cylinders, any quadric).
// A ray O + mu u (|u| = 1) meets the surface at the smallest positive root mu of F(O + mu u) = 0.
#pragma once

#include <cmath>
#include <variant>

#include <slvs/model/se3.hpp>

namespace slvs::inline model {

template <class S>
struct Plane {
  Vec3<S> n = Vec3<S>::UnitZ();
  S d = S(0);

  S value(const Vec3<S>& P) const { return n.dot(P) + d; }
  Vec3<S> gradient(const Vec3<S>&) const { return n; }
  // The plane in frame A when this one is in frame B and P_B = T * P_A.
  Plane pulled_back(const Pose<S>& T) const { return {T.R.transpose() * n, d + n.dot(T.p)}; }
  template <class T>
  Plane<T> cast() const {
    return {n.template cast<T>(), T(d)};
  }
};

template <class S>
struct Quadric {
  Mat3<S> Q = Mat3<S>::Identity();
  Vec3<S> q = Vec3<S>::Zero();
  S q0 = S(-1);

  S value(const Vec3<S>& P) const { return P.dot(Q * P) + S(2) * q.dot(P) + q0; }
  Vec3<S> gradient(const Vec3<S>& P) const { return S(2) * (Q * P + q); }
  Quadric pulled_back(const Pose<S>& T) const {
    return {T.R.transpose() * Q * T.R, T.R.transpose() * (Q * T.p + q),
            T.p.dot(Q * T.p) + S(2) * q.dot(T.p) + q0};
  }
  template <class T>
  Quadric<T> cast() const {
    return {Q.template cast<T>(), q.template cast<T>(), T(q0)};
  }
};

template <class S>
using Surface = std::variant<Plane<S>, Quadric<S>>;

template <class S>
Plane<S> plane_through(const Vec3<S>& point, const Vec3<S>& normal) {
  const Vec3<S> n = normal.normalized();
  return {n, -n.dot(point)};
}

template <class S>
Quadric<S> sphere(const Vec3<S>& center, S radius) {
  return {Mat3<S>::Identity(), -center, center.squaredNorm() - radius * radius};
}

// Local frame of a cylinder: columns (x = major direction, y = axis x x, z = axis).
template <class S>
Mat3<S> cylinder_frame(const Vec3<S>& axis, const Vec3<S>& major_direction) {
  const Vec3<S> z = axis.normalized();
  const Vec3<S> x = (major_direction - z * z.dot(major_direction)).normalized();
  Mat3<S> F;
  F.col(0) = x;
  F.col(1) = z.cross(x);
  F.col(2) = z;
  return F;
}

// (x/a)^2 + sign_b (y/b)^2 = 1 in the cylinder's local frame; sign_b = +1 elliptic, -1 hyperbolic.
template <class S>
Quadric<S> cylinder(const Vec3<S>& center, const Vec3<S>& axis, const Vec3<S>& major_direction, S a,
                    S b, S sign_b) {
  const Mat3<S> F = cylinder_frame(axis, major_direction);
  Mat3<S> D = Mat3<S>::Zero();
  D(0, 0) = S(1) / (a * a);
  D(1, 1) = sign_b / (b * b);
  const Mat3<S> Q = F * D * F.transpose();
  return {Q, -(Q * center), center.dot(Q * center) - S(1)};
}

template <class S>
Quadric<S> elliptic_cylinder(const Vec3<S>& center, const Vec3<S>& axis,
                             const Vec3<S>& major_direction, S a, S b) {
  return cylinder(center, axis, major_direction, a, b, S(1));
}

template <class S>
Quadric<S> hyperbolic_cylinder(const Vec3<S>& center, const Vec3<S>& axis,
                               const Vec3<S>& major_direction, S a, S b) {
  return cylinder(center, axis, major_direction, a, b, S(-1));
}

enum class RayHitStatus { kHit, kParallel, kMiss };

template <class S>
struct RayHit {
  RayHitStatus status = RayHitStatus::kMiss;
  S mu = S(0);
};

// Rays closer than this to parallel with a plane (|n . u| below it) are reported as kParallel.
inline constexpr double kParallelTolerance = 1e-9;

template <class S>
RayHit<S> intersect(const Plane<S>& plane, const Vec3<S>& O, const Vec3<S>& u) {
  using std::abs;
  const S nu = plane.n.dot(u);
  if (abs(nu) < S(kParallelTolerance)) return {RayHitStatus::kParallel, S(0)};
  const S mu = -(plane.n.dot(O) + plane.d) / nu;
  if (!(mu > S(0))) return {RayHitStatus::kMiss, mu};
  return {RayHitStatus::kHit, mu};
}

// a mu^2 + 2 b mu + c = 0 with a = u'Qu, b = u'(QO + q), c = F(O); stable root formulas.
template <class S>
RayHit<S> intersect(const Quadric<S>& quadric, const Vec3<S>& O, const Vec3<S>& u) {
  using std::abs;
  using std::sqrt;
  const S a = u.dot(quadric.Q * u);
  const S b = u.dot(quadric.Q * O + quadric.q);
  const S c = quadric.value(O);
  if (abs(a) < S(1e-14)) {  // degenerate: linear along this ray
    if (abs(b) < S(kParallelTolerance)) return {RayHitStatus::kParallel, S(0)};
    const S mu = -c / (S(2) * b);
    if (!(mu > S(0))) return {RayHitStatus::kMiss, mu};
    return {RayHitStatus::kHit, mu};
  }
  const S disc = b * b - a * c;
  if (disc < S(0)) return {RayHitStatus::kMiss, S(0)};
  const S root = sqrt(disc);
  const S h = b >= S(0) ? S(-(b + root)) : S(-(b - root));
  S m1 = h / a, m2 = (h != S(0)) ? c / h : h / a;
  if (m1 > m2) std::swap(m1, m2);
  if (m1 > S(0)) return {RayHitStatus::kHit, m1};
  if (m2 > S(0)) return {RayHitStatus::kHit, m2};
  return {RayHitStatus::kMiss, m2};
}

template <class S>
RayHit<S> intersect(const Surface<S>& surface, const Vec3<S>& O, const Vec3<S>& u) {
  return std::visit([&](const auto& s) { return intersect(s, O, u); }, surface);
}

template <class S>
Surface<S> pulled_back(const Surface<S>& surface, const Pose<S>& T) {
  return std::visit([&](const auto& s) { return Surface<S>(s.pulled_back(T)); }, surface);
}

// Unit normal at P (P on the surface).
template <class S>
Vec3<S> unit_normal(const Surface<S>& surface, const Vec3<S>& P) {
  return std::visit([&](const auto& s) { return Vec3<S>(s.gradient(P).normalized()); }, surface);
}

template <class S, class T>
Surface<T> cast_surface(const Surface<S>& surface) {
  return std::visit([](const auto& s) { return Surface<T>(s.template cast<T>()); }, surface);
}

}  // namespace slvs::inline model
