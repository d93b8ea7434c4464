// decoupled (the toolkit's reconstruction of the thesis' decoupled image-based set): inverse
// image coordinates of the cross,
//   alpha = (1/x1 + 1/x3) / 2,  beta = (1/y2 + 1/y4) / 2,
//   gamma = (L/4) (1/x1 - 1/x3 + 1/y2 - 1/y4),  L = the model's half-width.
// In perfect conditions these equal the plane parameters (Z = alpha X + beta Y + gamma) exactly.
#pragma once

#include <slvs/model/features/cross_points.hpp>

namespace slvs::inline model {

struct DecoupledFeatures {
  double half_width = 0.1;

  const char* name() const { return "decoupled"; }
  int dimension(std::size_t) const { return 3; }
  std::vector<std::string> component_names(std::size_t) const { return {"alpha", "beta", "gamma"}; }

  template <class S>
  VecX<S> value(const ImagePoints<S>& p) const {
    require_cross_points(p.size(), name());
    const S i1 = S(1) / p[0].x(), i2 = S(1) / p[1].y(), i3 = S(1) / p[2].x(), i4 = S(1) / p[3].y();
    VecX<S> s(3);
    s << (i1 + i3) / S(2), (i2 + i4) / S(2), S(half_width / 4) * (i1 - i3 + i2 - i4);
    return s;
  }

  template <class S>
  MatX<S> jacobian(const ImagePoints<S>& p) const {
    require_cross_points(p.size(), name());
    const S d1 = S(1) / (p[0].x() * p[0].x()), d2 = S(1) / (p[1].y() * p[1].y());
    const S d3 = S(1) / (p[2].x() * p[2].x()), d4 = S(1) / (p[3].y() * p[3].y());
    const S q = S(half_width / 4);
    MatX<S> J = MatX<S>::Zero(3, 8);
    J(0, 0) = -d1 / S(2), J(0, 4) = -d3 / S(2);
    J(1, 3) = -d2 / S(2), J(1, 7) = -d4 / S(2);
    J(2, 0) = -q * d1, J(2, 4) = q * d3, J(2, 3) = -q * d2, J(2, 7) = q * d4;
    return J;
  }
};

}  // namespace slvs::inline model
