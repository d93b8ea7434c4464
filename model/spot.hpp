// Laser spots: where each laser's ray meets the surface, seen by the camera; and how a spot moves
// when the camera moves with screw v = (V, W) (both in the camera frame, docs/math.md sections 1
// and 4).
//
// All quantities are in the camera frame C. The surface must already be expressed in C
// (pulled_back(surface_world, pose)).
#pragma once

#include <cmath>
#include <slvs/model/enum_names.hpp>

#include <slvs/model/camera.hpp>
#include <slvs/model/laser.hpp>
#include <slvs/model/surface.hpp>

namespace slvs::inline model {

enum class SpotStatus {
  kVisible,
  kMissesSurface,
  kParallelToSurface,
  kBehindCamera,
  kOutsideImage
};

constexpr auto names_of(SpotStatus) {
  return names_in_order<SpotStatus>(
      {"visible", "misses_surface", "parallel_to_surface", "behind_camera", "outside_image"});
}

template <class S>
struct Spot {
  SpotStatus status = SpotStatus::kMissesSurface;
  S mu = S(0);                        // ray parameter: P = O + mu u
  Vec3<S> P = Vec3<S>::Zero();        // spot, camera frame (m)
  Vec3<S> normal = Vec3<S>::UnitZ();  // unit surface normal at P, camera frame
  Vec2<S> x = Vec2<S>::Zero();        // normalised image point (X/Z, Y/Z)
  Vec2<S> pixel = Vec2<S>::Zero();    // pixel through the given camera
};

// The grazing limit of a spot: where |n . u| (unit surface normal, laser direction) drops
// below it, the simulator declares the spot lost and the certifier's validity margin ends.
inline constexpr double kGrazingIncidence = 1e-6;

// Casts one laser on the surface (camera frame) and images the spot with `camera`.
// Status order: misses/parallel, then behind camera (Z <= 0), then outside the image.
template <class S>
Spot<S> cast_spot(const Laser<S>& laser, const Surface<S>& surface_in_camera,
                  const PinholeCamera<S>& camera) {
  Spot<S> spot;
  const RayHit<S> hit = intersect(surface_in_camera, laser.origin, laser.direction);
  if (hit.status == RayHitStatus::kParallel) {
    spot.status = SpotStatus::kParallelToSurface;
    return spot;
  }
  if (hit.status == RayHitStatus::kMiss) return spot;
  spot.mu = hit.mu;
  spot.P = laser.origin + hit.mu * laser.direction;
  spot.normal = unit_normal(surface_in_camera, spot.P);
  using std::abs;
  if (abs(spot.normal.dot(laser.direction)) < S(kParallelTolerance)) {
    spot.status = SpotStatus::kParallelToSurface;
    return spot;
  }
  if (!(spot.P.z() > S(0))) {
    spot.status = SpotStatus::kBehindCamera;
    return spot;
  }
  spot.x = Vec2<S>(spot.P.x() / spot.P.z(), spot.P.y() / spot.P.z());
  spot.pixel = camera.pixel(spot.x);
  spot.status = camera.in_image(spot.pixel) ? SpotStatus::kVisible : SpotStatus::kOutsideImage;
  return spot;
}

template <class S>
std::vector<Spot<S>> cast_spots(const LaserSensor<S>& sensor, const Surface<S>& surface_in_camera,
                                const PinholeCamera<S>& camera) {
  std::vector<Spot<S>> spots;
  spots.reserve(sensor.size());
  for (const auto& laser : sensor) spots.push_back(cast_spot(laser, surface_in_camera, camera));
  return spots;
}

// d mu / dt = L_mu v with L_mu = -( n', (P x n)' ) / (n . u): only the tangent plane at the spot
// enters, so this serves every smooth surface.
template <class S>
Row6<S> spot_depth_interaction(const Laser<S>& laser, const Vec3<S>& P, const Vec3<S>& n) {
  const S nu = n.dot(laser.direction);
  Row6<S> L;
  L.template head<3>() = -n.transpose() / nu;
  L.template tail<3>() = -P.cross(n).transpose() / nu;
  return L;
}

// d x / dt = L_x v for the normalised image point of a laser spot:
//   L_x = (L_mu / Z) (u_x - x u_z, u_y - y u_z)'   (rank 1: the spot slides on its epipolar line).
template <class S>
Mat26<S> spot_image_interaction(const Laser<S>& laser, const Vec3<S>& P, const Vec3<S>& n) {
  const Row6<S> Lmu = spot_depth_interaction(laser, P, n);
  const S Z = P.z();
  const S x = P.x() / Z, y = P.y() / Z;
  const Vec3<S>& u = laser.direction;
  Mat26<S> L;
  L.row(0) = Lmu * ((u.x() - x * u.z()) / Z);
  L.row(1) = Lmu * ((u.y() - y * u.z()) / Z);
  return L;
}

template <class S>
Mat26<S> spot_image_interaction(const Laser<S>& laser, const Spot<S>& spot) {
  return spot_image_interaction(laser, spot.P, spot.normal);
}

// Classic interaction matrix of a point fixed on the object at normalised (x, y) and depth Z:
//   [-1/Z 0 x/Z xy -(1+x^2) y; 0 -1/Z y/Z 1+y^2 -xy -x]. Not valid for a laser spot.
template <class S>
Mat26<S> object_point_interaction(const Vec2<S>& p, const S& Z) {
  const S x = p.x(), y = p.y();
  Mat26<S> L;
  L << -S(1) / Z, S(0), x / Z, x * y, -(S(1) + x * x), y,  //
      S(0), -S(1) / Z, y / Z, S(1) + y * y, -x * y, -x;
  return L;
}

}  // namespace slvs::inline model
