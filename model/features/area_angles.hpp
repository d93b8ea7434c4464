// area_angles (the toolkit's reconstruction of "normalised area and angles"):
//   a_n = sqrt(a* / a),  a = |(p1 - p3) x (p2 - p4)| / 2   (a_n = Z / Z* on a parallel plane),
//   theta_a = atan(alpha_img), alpha_img = (1/x1 + 1/x3) / 2,
//   theta_b = atan(beta_img),  beta_img  = (1/y2 + 1/y4) / 2.
// a* is the area at the desired pose, fixed when the desired features are set.
#pragma once

#include <cmath>

#include <slvs/model/features/cross_points.hpp>

namespace slvs::inline model {

struct AreaAnglesFeatures {
  double reference_area = 1.0;  // a*, normalised image units

  const char* name() const { return "area_angles"; }
  int dimension(std::size_t) const { return 3; }
  std::vector<std::string> component_names(std::size_t) const {
    return {"area_ratio", "angle_alpha", "angle_beta"};
  }

  template <class S>
  static S signed_double_area(const ImagePoints<S>& p) {
    return cross2<S>(p[0] - p[2], p[1] - p[3]);
  }
  static double area(const ImagePoints<double>& p) {
    require_cross_points(p.size(), "area_angles");
    return std::abs(signed_double_area(p)) / 2.0;
  }

  template <class S>
  VecX<S> value(const ImagePoints<S>& p) const {
    using std::abs;
    using std::atan2;
    using std::sqrt;
    require_cross_points(p.size(), name());
    const S a = abs(signed_double_area(p)) / S(2);
    const S alpha_img = (S(1) / p[0].x() + S(1) / p[2].x()) / S(2);
    const S beta_img = (S(1) / p[1].y() + S(1) / p[3].y()) / S(2);
    VecX<S> s(3);  // atan(x) written atan2(x, 1), which every scalar type here provides
    s << sqrt(S(reference_area) / a), atan2(alpha_img, S(1)), atan2(beta_img, S(1));
    return s;
  }

  template <class S>
  MatX<S> jacobian(const ImagePoints<S>& p) const {
    using std::sqrt;
    require_cross_points(p.size(), name());
    const Vec2<S> d1 = p[0] - p[2], d2 = p[1] - p[3];
    const S c = cross2<S>(d1, d2);
    const S sign = c >= S(0) ? S(1) : S(-1);
    const S a = sign * c / S(2);
    // d a_n / d a = -sqrt(a*) / (2 a^{3/2});  d a / d c = sign / 2.
    const S k = -sqrt(S(reference_area)) / (S(2) * a * sqrt(a)) * sign / S(2);
    MatX<S> J = MatX<S>::Zero(3, 8);
    const Vec2<S> g1(d2.y(), -d2.x()), g2(-d1.y(), d1.x());  // dc/d d1, dc/d d2
    add_point_gradient<S>(J, 0, 0, k * g1);
    add_point_gradient<S>(J, 0, 2, -k * g1);
    add_point_gradient<S>(J, 0, 1, k * g2);
    add_point_gradient<S>(J, 0, 3, -k * g2);
    const S ai = (S(1) / p[0].x() + S(1) / p[2].x()) / S(2);
    const S bi = (S(1) / p[1].y() + S(1) / p[3].y()) / S(2);
    const S ka = S(1) / (S(1) + ai * ai), kb = S(1) / (S(1) + bi * bi);
    J(1, 0) = -ka / (S(2) * p[0].x() * p[0].x());
    J(1, 4) = -ka / (S(2) * p[2].x() * p[2].x());
    J(2, 3) = -kb / (S(2) * p[1].y() * p[1].y());
    J(2, 7) = -kb / (S(2) * p[3].y() * p[3].y());
    return J;
  }
};

}  // namespace slvs::inline model
