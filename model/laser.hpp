// Lasers of the structured-light emitter, rigidly mounted on the camera, in the camera frame.
// Laser k casts the ray P(mu) = origin + mu * direction, mu > 0, |direction| = 1.
#pragma once

#include <slvs/model/se3.hpp>

namespace slvs::inline model {

template <class S>
struct Laser {
  Vec3<S> origin = Vec3<S>::Zero();
  Vec3<S> direction = Vec3<S>::UnitZ();

  template <class T>
  Laser<T> cast() const {
    return {origin.template cast<T>(), direction.template cast<T>()};
  }

  // Constant direction (not normalised) of the laser's epipolar line in the normalised image:
  // the image of the ray moves along (u_z O_x - u_x O_z, u_z O_y - u_y O_z).
  Vec2<S> epipolar_direction() const {
    return {direction.z() * origin.x() - direction.x() * origin.z(),
            direction.z() * origin.y() - direction.y() * origin.z()};
  }
};

template <class S>
using LaserSensor = std::vector<Laser<S>>;

// Nominal cross: four lasers parallel to z, origins (L,0,0), (0,L,0), (-L,0,0), (0,-L,0).
template <class S>
LaserSensor<S> nominal_cross(S half_width) {
  const S z(0);
  return {{Vec3<S>(half_width, z, z), Vec3<S>::UnitZ()},
          {Vec3<S>(z, half_width, z), Vec3<S>::UnitZ()},
          {Vec3<S>(-half_width, z, z), Vec3<S>::UnitZ()},
          {Vec3<S>(z, -half_width, z), Vec3<S>::UnitZ()}};
}

// The sensor moved rigidly: origin -> R origin + t, direction -> R direction.
template <class S>
LaserSensor<S> moved_sensor(const LaserSensor<S>& sensor, const Mat3<S>& R, const Vec3<S>& t) {
  LaserSensor<S> out;
  out.reserve(sensor.size());
  for (const auto& l : sensor) out.push_back({R * l.origin + t, R * l.direction});
  return out;
}

// One laser's own error, about its origin: origin -> origin + t, direction -> R direction.
template <class S>
Laser<S> perturbed_laser(const Laser<S>& laser, const Mat3<S>& R, const Vec3<S>& t) {
  return {laser.origin + t, R * laser.direction};
}

template <class S, class T>
LaserSensor<T> cast_sensor(const LaserSensor<S>& sensor) {
  LaserSensor<T> out;
  for (const auto& l : sensor) out.push_back(l.template cast<T>());
  return out;
}

}  // namespace slvs::inline model
