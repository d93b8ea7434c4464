// Fixed-size Eigen aliases over a generic scalar S (double, Eigen::AutoDiffScalar, intervals).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace slvs::inline model {

template <class S>
using Vec2 = Eigen::Matrix<S, 2, 1>;
template <class S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S>
using Vec6 = Eigen::Matrix<S, 6, 1>;
template <class S>
using VecX = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <class S>
using Mat2 = Eigen::Matrix<S, 2, 2>;
template <class S>
using Mat3 = Eigen::Matrix<S, 3, 3>;
template <class S>
using Row6 = Eigen::Matrix<S, 1, 6>;
template <class S>
using Mat26 = Eigen::Matrix<S, 2, 6>;
template <class S>
using MatX6 = Eigen::Matrix<S, Eigen::Dynamic, 6>;
template <class S>
using MatX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;

// Image points of the spots, one per laser, in normalised coordinates (x = X/Z, y = Y/Z).
template <class S>
using ImagePoints = std::vector<Vec2<S>>;

// 2D cross product a_x b_y - a_y b_x.
template <class S>
S cross2(const Vec2<S>& a, const Vec2<S>& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Converts a double-valued Eigen object to scalar S.
template <class S, class Derived>
auto cast_to(const Eigen::MatrixBase<Derived>& m) {
  return m.template cast<S>().eval();
}

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

}  // namespace slvs::inline model
