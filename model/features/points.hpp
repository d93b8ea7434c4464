// points: the image points of the N spots, either both coordinates (s = (x1, y1, ..., xN, yN))
// or the coordinate of each spot along its nominal epipolar line (s_k = e_k . x_k, e_k the unit
// epipolar direction of the model laser k; for the cross s = (x1, y2, -x3, -y4)).
#pragma once

#include <stdexcept>
#include <string>

#include <slvs/model/features/cross_points.hpp>
#include <slvs/model/laser.hpp>

namespace slvs::inline model {

struct PointFeatures {
  bool along_epipolar = false;
  std::vector<Eigen::Vector2d> epipolar_directions;  // unit, one per model laser

  static PointFeatures xy() { return {}; }
  static PointFeatures epipolar(const LaserSensor<double>& model_sensor) {
    PointFeatures f{true, {}};
    for (std::size_t k = 0; k < model_sensor.size(); ++k) {
      const Eigen::Vector2d d = model_sensor[k].epipolar_direction();
      if (d.norm() < 1e-12)
        throw std::invalid_argument("points features: laser " + std::to_string(k) +
                                    " passes through the optical centre (no epipolar line)");
      f.epipolar_directions.push_back(d.normalized());
    }
    return f;
  }

  const char* name() const { return "points"; }
  int dimension(std::size_t spots) const { return along_epipolar ? int(spots) : 2 * int(spots); }
  std::vector<std::string> component_names(std::size_t spots) const {
    std::vector<std::string> names;
    for (std::size_t k = 1; k <= spots; ++k) {
      const std::string index = std::to_string(k);  // (GCC 12 warns on "literal" + string)
      if (along_epipolar) {
        names.push_back(std::string("t").append(index));
      } else {
        names.push_back(std::string("x").append(index));
        names.push_back(std::string("y").append(index));
      }
    }
    return names;
  }

  template <class S>
  VecX<S> value(const ImagePoints<S>& p) const {
    VecX<S> s(dimension(p.size()));
    for (std::size_t k = 0; k < p.size(); ++k) {
      if (along_epipolar)
        s(k) = cast_to<S>(epipolar_directions.at(k)).dot(p[k]);
      else
        s.template segment<2>(2 * k) = p[k];
    }
    return s;
  }

  template <class S>
  MatX<S> jacobian(const ImagePoints<S>& p) const {
    const int n = int(p.size());
    if (!along_epipolar) return MatX<S>::Identity(2 * n, 2 * n);
    MatX<S> J = MatX<S>::Zero(n, 2 * n);
    for (int k = 0; k < n; ++k)
      add_point_gradient<S>(J, k, k, cast_to<S>(epipolar_directions.at(k)));
    return J;
  }
};

}  // namespace slvs::inline model
