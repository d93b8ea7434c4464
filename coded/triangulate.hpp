// Triangulation of decoded projector coordinates (docs/coded_light.md), camera frame, metres.
//
// Plane (single-axis) triangulation. The camera's ray through a camera pixel (distortion removed
// by PinholeCamera::normalised), X(t) = o + t d, |d| = 1, meets the set of points whose projector
// coordinate u_p (or v_p) equals the decoded value. Without projector distortion that set is a
// plane through the projector centre, X_p.x - x_n X_p.z = 0 with x_n = (u_p - u0) / fx, solved in
// closed form. With k1, k2 it is a curved surface: Newton's method on f(t) = u_p(X(t)) - value
// along the camera ray, started at the plane solution (12 steps; kNoConvergence when the final
// residual exceeds 1e-6 projector pixels). The derivative of the solution with respect to the
// decoded value, dX/du_p = d / (df/dt), is reported: the depth error per projector pixel of
// decoding error, to first order.
//
// Ray (two-axis) triangulation. The camera ray and the projector's ray of (u_p, v_p)
// (Projector::ray) are generally skew: the point is the midpoint of their common perpendicular
// and the gap is its length (0 for exact data; grows with decoding and calibration errors).
//
// Failure. A result is either kOk with a finite point, or a stated cause with point = 0: inputs
// not finite (an undecoded NaN), a ray parallel to the plane (or to the other ray), the solution
// behind the camera (t <= 0) or behind the projector (Z_p <= 0), projector coordinates outside
// the projector's image, or Newton not converged. Never a NaN without a cause.
//
// Templated over S (double, Eigen::AutoDiffScalar, intervals), like model/camera.hpp.
#pragma once

#include <cmath>

#include <slvs/coded/projector.hpp>
#include <slvs/model/enum_names.hpp>

namespace slvs::inline coded {

// Which projector coordinate a plane triangulation is given.
enum class ProjectorAxis { kU, kV };
constexpr auto names_of(ProjectorAxis) {
  return names_in_order<ProjectorAxis>({"u", "v"});
}

enum class TriangulationStatus {
  kOk,
  kNotFinite,         // an input (or the solution) is NaN or infinite
  kParallel,          // the camera ray is parallel to the plane (or to the projector ray)
  kBehindCamera,      // the solution is at t <= 0 on the camera ray
  kBehindProjector,   // Z_p <= 0 (plane), or behind the projector's ray origin (ray)
  kOutsideProjector,  // (u_p, v_p) of the solution outside [0, width) x [0, height)
  kNoConvergence,     // Newton (projector distortion) left a residual above 1e-6 px
};
constexpr auto names_of(TriangulationStatus) {
  return names_in_order<TriangulationStatus>({"ok", "not_finite", "parallel", "behind_camera",
                                              "behind_projector", "outside_projector",
                                              "no_convergence"});
}

template <class S>
struct Triangulation {
  TriangulationStatus status = TriangulationStatus::kNotFinite;
  Vec3<S> point = Vec3<S>::Zero();         // camera frame, m (0 unless ok)
  Vec2<S> projector_px = Vec2<S>::Zero();  // (u_p, v_p) of the point (plane: the other one found)
  S gap = S(0);                            // ray: distance between the two rays, m; plane: 0
  // Plane only: d point / d value (m per projector pixel) and its z, the depth error per pixel.
  Vec3<S> point_per_pixel = Vec3<S>::Zero();
  S depth_per_pixel = S(0);

  bool ok() const { return status == TriangulationStatus::kOk; }
};

// A camera ray whose cosine with the plane's normal is below this is parallel to the plane.
inline constexpr double kPlaneParallelTolerance = 1e-9;

namespace triangulate_detail {

template <class S>
bool finite(const S& v) {
  using std::abs;
  return v == v && abs(v) < S(1e300);
}

template <class S, int N>
bool finite(const Eigen::Matrix<S, N, 1>& v) {
  for (int i = 0; i < N; ++i)
    if (!finite(v[i])) return false;
  return true;
}

template <class S>
Triangulation<S> failed(TriangulationStatus status) {
  Triangulation<S> r;
  r.status = status;
  return r;
}

}  // namespace triangulate_detail

// The point of `ray` (camera frame) whose projector coordinate along `axis` is `value`.
template <class S>
Triangulation<S> triangulate_plane(const Ray<S>& ray, const Projector<S>& projector,
                                   ProjectorAxis axis, const S& value) {
  using std::abs;
  using std::sqrt;
  using triangulate_detail::failed;
  using triangulate_detail::finite;
  using Status = TriangulationStatus;
  if (!finite(value) || !finite(ray.origin) || !finite(ray.direction))
    return failed<S>(Status::kNotFinite);
  const int k = axis == ProjectorAxis::kU ? 0 : 1;
  const PinholeCamera<S>& lens = projector.lens;
  const Mat3<S> Rt = projector.camera_from_projector.R.transpose();
  const Vec3<S> a = Rt * ray.direction;                                     // dX_p / dt
  const Vec3<S> b = Rt * (ray.origin - projector.camera_from_projector.p);  // X_p(0)
  const S focal = k == 0 ? lens.fx : lens.fy;
  const S centre = k == 0 ? lens.u0 : lens.v0;
  // The plane X_p[k] - x_n X_p.z = 0 (distorted normalised coordinate taken as undistorted).
  const S xn = (value - centre) / focal;
  const S den = a[k] - xn * a.z();
  if (!(abs(den) >= S(kPlaneParallelTolerance) * sqrt(S(1) + xn * xn)))
    return failed<S>(Status::kParallel);
  S t = -(b[k] - xn * b.z()) / den;
  // f(t) = pixel_k(X_p(t)) - value and df/dt.
  S f(0), dfdt(0);
  Vec2<S> px = Vec2<S>::Zero();
  auto evaluate = [&](const S& tt) {
    const Vec3<S> X = tt * a + b;
    const Vec2<S> x(X.x() / X.z(), X.y() / X.z());
    const Vec2<S> dx((a.x() * X.z() - X.x() * a.z()) / (X.z() * X.z()),
                     (a.y() * X.z() - X.y() * a.z()) / (X.z() * X.z()));
    px = lens.pixel(x);
    f = px[k] - value;
    dfdt = (lens.pixel_jacobian(x) * dx)[k];
    return X.z() > S(0);
  };
  if (lens.has_distortion()) {
    for (int i = 0; i < 12; ++i) {
      if (!evaluate(t) || !finite(f) || !finite(dfdt) || dfdt == S(0)) break;
      t -= f / dfdt;
    }
  }
  const bool in_front = evaluate(t);
  if (!finite(t) || !finite(f) || !finite(dfdt)) return failed<S>(Status::kNotFinite);
  if (!(t > S(0))) return failed<S>(Status::kBehindCamera);
  if (!in_front) return failed<S>(Status::kBehindProjector);
  if (!(abs(f) <= S(1e-6))) return failed<S>(Status::kNoConvergence);
  px[k] = value;  // exact by construction (f ~ 0)
  if (!projector.in_image(px)) return failed<S>(Status::kOutsideProjector);
  if (dfdt == S(0)) return failed<S>(Status::kParallel);
  Triangulation<S> r;
  r.status = Status::kOk;
  r.point = ray.at(t);
  r.projector_px = px;
  r.point_per_pixel = ray.direction / dfdt;
  r.depth_per_pixel = r.point_per_pixel.z();
  return r;
}

// Column (u_p) triangulation of a camera pixel (camera pixel coordinates, e.g. a centre
// (c + 0.5, r + 0.5)).
template <class S>
Triangulation<S> triangulate_column(const PinholeCamera<S>& camera, const Projector<S>& projector,
                                    const Vec2<S>& camera_px, const S& u_p) {
  return triangulate_plane(camera_ray(camera, camera_px), projector, ProjectorAxis::kU, u_p);
}

// Row (v_p) triangulation of a camera pixel.
template <class S>
Triangulation<S> triangulate_row(const PinholeCamera<S>& camera, const Projector<S>& projector,
                                 const Vec2<S>& camera_px, const S& v_p) {
  return triangulate_plane(camera_ray(camera, camera_px), projector, ProjectorAxis::kV, v_p);
}

// Ray triangulation: midpoint of the common perpendicular of `ray` (camera frame) and the
// projector's ray of `projector_px`; gap = the perpendicular's length. Rays whose angle has
// sin^2 below 1e-12 are parallel.
template <class S>
Triangulation<S> triangulate_rays(const Ray<S>& ray, const Projector<S>& projector,
                                  const Vec2<S>& projector_px) {
  using triangulate_detail::failed;
  using triangulate_detail::finite;
  using Status = TriangulationStatus;
  if (!finite(projector_px) || !finite(ray.origin) || !finite(ray.direction))
    return failed<S>(Status::kNotFinite);
  if (!projector.in_image(projector_px)) return failed<S>(Status::kOutsideProjector);
  const Ray<S> light = projector.ray(projector_px);
  const Vec3<S> w = ray.origin - light.origin;
  const S b = ray.direction.dot(light.direction);
  const S d = ray.direction.dot(w);
  const S e = light.direction.dot(w);
  const S den = S(1) - b * b;
  if (!(den >= S(1e-12))) return failed<S>(Status::kParallel);
  const S t_camera = (b * e - d) / den;
  const S t_projector = (e - b * d) / den;
  if (!finite(t_camera) || !finite(t_projector)) return failed<S>(Status::kNotFinite);
  if (!(t_camera > S(0))) return failed<S>(Status::kBehindCamera);
  if (!(t_projector > S(0))) return failed<S>(Status::kBehindProjector);
  const Vec3<S> on_camera = ray.at(t_camera);
  const Vec3<S> on_projector = light.at(t_projector);
  Triangulation<S> r;
  r.status = Status::kOk;
  r.point = (on_camera + on_projector) / S(2);
  r.projector_px = projector_px;
  r.gap = (on_camera - on_projector).norm();
  return r;
}

// Ray triangulation of a camera pixel and its decoded (u_p, v_p).
template <class S>
Triangulation<S> triangulate_rays(const PinholeCamera<S>& camera, const Projector<S>& projector,
                                  const Vec2<S>& camera_px, const Vec2<S>& projector_px) {
  return triangulate_rays(camera_ray(camera, camera_px), projector, projector_px);
}

}  // namespace slvs::inline coded
