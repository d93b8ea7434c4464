// Shared helpers of the feature sets defined on the four-laser cross (docs/math.md section 5).
// Image points are ordered as the nominal cross: p1 on +x, p2 on +y, p3 on -x, p4 on -y.
// Jacobians are with respect to the stacked vector (x1, y1, x2, y2, x3, y3, x4, y4).
#pragma once

#include <stdexcept>
#include <string>

#include <slvs/model/types.hpp>

namespace slvs::inline model {

inline void require_cross_points(std::size_t count, const char* set_name) {
  if (count != 4)
    throw std::invalid_argument(std::string(set_name) + " features need the 4-laser cross, got " +
                                std::to_string(count) + " spots");
}

// Writes the 1x2 gradient g of a scalar w.r.t. point k into row r of J.
template <class S>
void add_point_gradient(MatX<S>& J, int r, int k, const Vec2<S>& g) {
  J(r, 2 * k) += g.x();
  J(r, 2 * k + 1) += g.y();
}

}  // namespace slvs::inline model
