// points_combination: linear combinations of the cross' image coordinates that decouple L* exactly
// (and are coupled away from the goal):
//   sigma_z = (x1 - x3 + y2 - y4) / 4,  sigma_x = (y2 + y4) / 2,  sigma_y = (x1 + x3) / 2.
#pragma once

#include <slvs/model/features/cross_points.hpp>

namespace slvs::inline model {

struct PointsCombinationFeatures {
  const char* name() const { return "points_combination"; }
  int dimension(std::size_t) const { return 3; }
  std::vector<std::string> component_names(std::size_t) const {
    return {"sigma_z", "sigma_x", "sigma_y"};
  }

  template <class S>
  VecX<S> value(const ImagePoints<S>& p) const {
    require_cross_points(p.size(), name());
    VecX<S> s(3);
    s << (p[0].x() - p[2].x() + p[1].y() - p[3].y()) / S(4), (p[1].y() + p[3].y()) / S(2),
        (p[0].x() + p[2].x()) / S(2);
    return s;
  }

  template <class S>
  MatX<S> jacobian(const ImagePoints<S>& p) const {
    require_cross_points(p.size(), name());
    MatX<S> J = MatX<S>::Zero(3, 8);
    J(0, 0) = S(0.25), J(0, 4) = S(-0.25), J(0, 3) = S(0.25), J(0, 7) = S(-0.25);
    J(1, 3) = S(0.5), J(1, 7) = S(0.5);
    J(2, 0) = S(0.5), J(2, 4) = S(0.5);
    return J;
  }
};

}  // namespace slvs::inline model
