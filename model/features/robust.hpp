// robust (misalignment-invariant, the toolkit's construction). c = p1 + t (p3 - p1)
// = p2 + u (p4 - p2) is the intersection of the diagonals p1p3 and p2p4;
//   rho13 = (|p1-c| - |p3-c|) / (|p1-c| + |p3-c|),  rho24 likewise,
//   inv_d = 1/d, d = (|p1 - p3| + |p2 - p4|) / 2.
// When c lies inside both segments (always so for a cross on a plane in front of the camera)
// rho13 = 2t - 1 and rho24 = 2u - 1, which is what is computed: smooth everywhere.
// rho = 0 exactly on a parallel plane, whatever the rigid misalignment of a parallel cross and
// the principal-point error; inv_d is proportional to the depth there.
#pragma once

#include <slvs/model/features/cross_points.hpp>

namespace slvs::inline model {

// The diagonals of the cross and where they meet: c = p1 + t (p3 - p1) = p2 + u (p4 - p2).
template <class S>
struct CrossDiagonals {
  Vec2<S> d1, d2, w;  // p3 - p1, p4 - p2, p2 - p1
  S D, t, u;          // D = cross(d1, d2)
  explicit CrossDiagonals(const ImagePoints<S>& p)
      : d1(p[2] - p[0]),
        d2(p[3] - p[1]),
        w(p[1] - p[0]),
        D(cross2<S>(d1, d2)),
        t(cross2<S>(w, d2) / D),
        u(cross2<S>(w, d1) / D) {}
};

struct RobustFeatures {
  const char* name() const { return "robust"; }
  int dimension(std::size_t) const { return 3; }
  std::vector<std::string> component_names(std::size_t) const {
    return {"rho13", "rho24", "inv_d"};
  }

  template <class S>
  VecX<S> value(const ImagePoints<S>& p) const {
    require_cross_points(p.size(), name());
    const CrossDiagonals<S> c(p);
    VecX<S> s(3);
    s << S(2) * c.t - S(1), S(2) * c.u - S(1), S(2) / (c.d1.norm() + c.d2.norm());
    return s;
  }

  template <class S>
  MatX<S> jacobian(const ImagePoints<S>& p) const {
    require_cross_points(p.size(), name());
    const CrossDiagonals<S> c(p);
    const Vec2<S>&d1 = c.d1, &d2 = c.d2, &w = c.w;
    const S &D = c.D, &t = c.t, &u = c.u;
    // Gradients of cross(a, b): d/da = (b_y, -b_x), d/db = (-a_y, a_x).
    auto da = [](const Vec2<S>& b) { return Vec2<S>(b.y(), -b.x()); };
    auto db = [](const Vec2<S>& a) { return Vec2<S>(-a.y(), a.x()); };
    // D = cross(d1, d2), d1 = p3 - p1, d2 = p4 - p2.
    const Vec2<S> D1 = -da(d2), D2 = -db(d1), D3 = da(d2), D4 = db(d1);
    // Nt = cross(w, d2), w = p2 - p1.
    const Vec2<S> T1 = -da(d2), T2 = da(d2) - db(w), T4 = db(w);
    // Nu = cross(w, d1).
    const Vec2<S> U1 = -da(d1) - db(w), U2 = da(d1), U3 = db(w);
    MatX<S> J = MatX<S>::Zero(3, 8);
    const S k = S(2) / D;
    add_point_gradient<S>(J, 0, 0, k * (T1 - t * D1));
    add_point_gradient<S>(J, 0, 1, k * (T2 - t * D2));
    add_point_gradient<S>(J, 0, 2, k * (-t * D3));
    add_point_gradient<S>(J, 0, 3, k * (T4 - t * D4));
    add_point_gradient<S>(J, 1, 0, k * (U1 - u * D1));
    add_point_gradient<S>(J, 1, 1, k * (U2 - u * D2));
    add_point_gradient<S>(J, 1, 2, k * (U3 - u * D3));
    add_point_gradient<S>(J, 1, 3, k * (-u * D4));
    const S n1 = d1.norm(), n2 = d2.norm(), sum = n1 + n2;
    const S m = -S(2) / (sum * sum);
    add_point_gradient<S>(J, 2, 0, m * (-d1 / n1));
    add_point_gradient<S>(J, 2, 2, m * (d1 / n1));
    add_point_gradient<S>(J, 2, 1, m * (-d2 / n2));
    add_point_gradient<S>(J, 2, 3, m * (d2 / n2));
    return J;
  }
};

}  // namespace slvs::inline model
