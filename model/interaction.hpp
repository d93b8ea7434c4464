// Measurement and interaction matrices of laser feature sets: truth vs the controller's model.
//
// Truth: the true sensor casts spots on the true surface (camera frame), the true camera turns
// them into pixels. The controller reads the pixels back with its model camera into measured
// normalised points x~ and computes s = s(x~). Hence the *true* interaction matrix, the exact
// derivative of the measured s w.r.t. the camera screw v = (V, W) (camera frame), is
//   L = ds/dx~ * blockdiag_k(dx~_k/dx_k) * [L_x_k]_k,
// with L_x_k the spot image interaction matrix (spot.hpp) of the true laser k.
// The controller's *estimate* L_hat uses only its model: each x~_k is triangulated on the model
// laser k, a plane is fitted through the triangulated spots, and
//   L_hat = ds/dx~ * [L_x(model laser k, model spot k, fitted normal)]_k.
#pragma once

#include <slvs/model/features/feature_set.hpp>
#include <slvs/model/plane_interaction.hpp>
#include <slvs/model/spot.hpp>

namespace slvs::inline model {

template <class S>
struct LaserMeasurement {
  std::vector<Spot<S>> spots;  // true spots (camera frame); pixels from the true camera
  ImagePoints<S> measured;     // x~: pixels read back through the model camera
  bool all_visible = false;
  int first_lost = -1;  // index of the first spot not visible, or -1
};

template <class S>
LaserMeasurement<S> measure_spots(const LaserSensor<S>& true_sensor,
                                  const PinholeCamera<S>& true_camera,
                                  const PinholeCamera<S>& model_camera,
                                  const Surface<S>& surface_in_camera) {
  LaserMeasurement<S> m;
  m.spots = cast_spots(true_sensor, surface_in_camera, true_camera);
  m.all_visible = true;
  for (std::size_t k = 0; k < m.spots.size(); ++k) {
    if (m.spots[k].status != SpotStatus::kVisible) {
      if (m.all_visible) m.first_lost = int(k);
      m.all_visible = false;
    }
    m.measured.push_back(model_camera.normalised(m.spots[k].pixel));
  }
  return m;
}

// Stacks per-spot 2x6 image interaction matrices, each premultiplied by its 2x2 measurement
// Jacobian when given.
template <class S>
MatX6<S> stacked_point_interaction(const std::vector<Mat26<S>>& Lx,
                                   const std::vector<Mat2<S>>* measurement_jacobians = nullptr) {
  MatX6<S> L(2 * Lx.size(), 6);
  for (std::size_t k = 0; k < Lx.size(); ++k)
    L.template middleRows<2>(2 * k) =
        measurement_jacobians ? Mat26<S>((*measurement_jacobians)[k] * Lx[k]) : Lx[k];
  return L;
}

// True L of the measured features (all spots must be visible).
template <class S>
MatX6<S> true_interaction(const LaserFeatureSet& set, const LaserSensor<S>& true_sensor,
                          const PinholeCamera<S>& true_camera, const PinholeCamera<S>& model_camera,
                          const LaserMeasurement<S>& m) {
  std::vector<Mat26<S>> Lx;
  std::vector<Mat2<S>> J;
  for (std::size_t k = 0; k < m.spots.size(); ++k) {
    Lx.push_back(spot_image_interaction(true_sensor[k], m.spots[k]));
    J.push_back(measurement_jacobian(true_camera, model_camera, m.spots[k].x, m.measured[k]));
  }
  return feature_jacobian<S>(set, m.measured) * stacked_point_interaction(Lx, &J);
}

// The controller's plane estimate (camera frame) from measured points on its model lasers.
template <class S>
Plane<S> model_plane(const LaserSensor<double>& model_sensor, const ImagePoints<S>& measured) {
  const VecX<S> abg = Plane3dFeatures{model_sensor}.value<S>(measured);
  return plane_normal_form(PlaneDepth<S>{abg(0), abg(1), abg(2)});
}

// The controller's L_hat at the measured points.
template <class S>
MatX6<S> model_interaction(const LaserFeatureSet& set, const LaserSensor<double>& model_sensor,
                           const ImagePoints<S>& measured) {
  const Plane<S> plane = model_plane(model_sensor, measured);
  std::vector<Mat26<S>> Lx;
  for (std::size_t k = 0; k < measured.size(); ++k) {
    const Laser<S> laser = model_sensor[k].cast<S>();
    const Vec3<S> P = laser.origin + triangulate_on_laser(laser, measured[k]) * laser.direction;
    Lx.push_back(spot_image_interaction(laser, P, plane.n));
  }
  return feature_jacobian<S>(set, measured) * stacked_point_interaction(Lx);
}

}  // namespace slvs::inline model
