// Pinhole camera with optional radial distortion.
//
//   normalised point x = (X/Z, Y/Z) of a camera-frame point (X, Y, Z), Z > 0;
//   distorted x_d = x (1 + k1 r^2 + k2 r^4), r^2 = |x|^2;
//   pixel (u, v) = (u0 + fx x_d, v0 + fy y_d), inside the image when 0 <= u < width, 0 <= v <
//   height.
#pragma once

#include <cmath>

#include <slvs/model/types.hpp>

namespace slvs::inline model {

template <class S>
struct PinholeCamera {
  S fx = S(800), fy = S(800), u0 = S(320), v0 = S(240), k1 = S(0), k2 = S(0);
  int width = 640, height = 480;

  template <class T>
  PinholeCamera<T> cast() const {
    return {T(fx), T(fy), T(u0), T(v0), T(k1), T(k2), width, height};
  }

  bool has_distortion() const { return !(k1 == S(0) && k2 == S(0)); }

  Vec2<S> distort(const Vec2<S>& x) const {
    const S r2 = x.squaredNorm();
    return x * (S(1) + k1 * r2 + k2 * r2 * r2);
  }

  // d distort / d x = (1 + k1 r^2 + k2 r^4) I + (2 k1 + 4 k2 r^2) x x'.
  Mat2<S> distortion_jacobian(const Vec2<S>& x) const {
    const S r2 = x.squaredNorm();
    return Mat2<S>::Identity() * (S(1) + k1 * r2 + k2 * r2 * r2) +
           (S(2) * k1 + S(4) * k2 * r2) * x * x.transpose();
  }

  Vec2<S> pixel(const Vec2<S>& x) const {
    const Vec2<S> xd = distort(x);
    return {u0 + fx * xd.x(), v0 + fy * xd.y()};
  }

  // d pixel / d x (normalised, undistorted).
  Mat2<S> pixel_jacobian(const Vec2<S>& x) const {
    Mat2<S> K = Mat2<S>::Zero();
    K(0, 0) = fx;
    K(1, 1) = fy;
    return K * distortion_jacobian(x);
  }

  // Inverse of pixel(): removes the distortion by Newton's method (exact when k1 = k2 = 0).
  Vec2<S> normalised(const Vec2<S>& px) const {
    const Vec2<S> xd((px.x() - u0) / fx, (px.y() - v0) / fy);
    if (!has_distortion()) return xd;
    Vec2<S> x = xd;
    for (int i = 0; i < 20; ++i) {
      const Vec2<S> r = distort(x) - xd;
      x -= distortion_jacobian(x).inverse() * r;
    }
    return x;
  }

  bool in_image(const Vec2<S>& px) const {
    return px.x() >= S(0) && px.y() >= S(0) && px.x() < S(width) && px.y() < S(height);
  }

  // Smallest distance (pixels) from px to the image border; negative outside.
  S border_margin(const Vec2<S>& px) const {
    using std::min;
    return min(min(px.x(), S(width) - px.x()), min(px.y(), S(height) - px.y()));
  }
};

// Jacobian d x~ / d x of the measured normalised point x~ = model.normalised(truth.pixel(x)):
// the true camera makes the pixel, the controller's model reads it back.
template <class S>
Mat2<S> measurement_jacobian(const PinholeCamera<S>& truth, const PinholeCamera<S>& model,
                             const Vec2<S>& x_true, const Vec2<S>& x_measured) {
  return model.pixel_jacobian(x_measured).inverse() * truth.pixel_jacobian(x_true);
}

}  // namespace slvs::inline model
