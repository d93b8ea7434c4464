// plane3d: triangulate each spot on its model laser, fit the plane Z = alpha X + beta Y + gamma
// by least squares, s = (alpha, beta, gamma) (camera frame, metres).
//
// Triangulation of measured point x = (x, y) on model laser (O, u): the ray parameter minimising
// the algebraic residual (O + mu u) - (x, y, 1) Z, i.e. mu = a.b / a.a with
//   a = (u_x - x u_z, u_y - y u_z),  b = (x O_z - O_x, y O_z - O_y).
// Plane fit: theta = (A'A)^-1 A' z with rows A_k = (X_k, Y_k, 1), z_k = Z_k (needs >= 3 spots not
// on one line).
#pragma once

#include <stdexcept>

#include <slvs/model/features/cross_points.hpp>
#include <slvs/model/laser.hpp>

namespace slvs::inline model {

// Ray parameter of the model laser's point seen at x, and its gradient d mu / d x.
template <class S>
S triangulate_on_laser(const Laser<S>& laser, const Vec2<S>& x, Vec2<S>* gradient = nullptr) {
  const Vec3<S>& O = laser.origin;
  const Vec3<S>& u = laser.direction;
  const Vec2<S> a(u.x() - x.x() * u.z(), u.y() - x.y() * u.z());
  const Vec2<S> b(x.x() * O.z() - O.x(), x.y() * O.z() - O.y());
  const S aa = a.dot(a), ab = a.dot(b);
  const S mu = ab / aa;
  if (gradient) {
    // d a / d x = -u_z e_x, d b / d x = O_z e_x (same for y).
    for (int i = 0; i < 2; ++i) {
      const S dab = -u.z() * b(i) + a(i) * O.z();
      const S daa = S(-2) * u.z() * a(i);
      (*gradient)(i) = (dab * aa - ab * daa) / (aa * aa);
    }
  }
  return mu;
}

struct Plane3dFeatures {
  LaserSensor<double> model_sensor;

  const char* name() const { return "plane3d"; }
  int dimension(std::size_t) const { return 3; }
  std::vector<std::string> component_names(std::size_t) const { return {"alpha", "beta", "gamma"}; }

  template <class S>
  void check(const ImagePoints<S>& p) const {
    if (p.size() != model_sensor.size() || p.size() < 3)
      throw std::invalid_argument("plane3d features need one point per model laser (>= 3)");
  }

  // The least-squares system of the plane fit: rows (X_k, Y_k, 1) and right-hand side Z_k of the
  // spots triangulated on the model lasers (with d mu_k / d(x_k, y_k) when dmu is given).
  template <class S>
  struct PlaneFit {
    Eigen::Matrix<S, Eigen::Dynamic, 3> A;
    VecX<S> z;
  };
  template <class S>
  PlaneFit<S> plane_fit(const ImagePoints<S>& p, std::vector<Vec2<S>>* dmu) const {
    check(p);
    const int n = int(p.size());
    PlaneFit<S> fit{Eigen::Matrix<S, Eigen::Dynamic, 3>(n, 3), VecX<S>(n)};
    if (dmu) dmu->resize(n);
    for (int k = 0; k < n; ++k) {
      const Laser<S> laser = model_sensor[k].cast<S>();
      const Vec3<S> P =
          laser.origin +
          triangulate_on_laser(laser, p[k], dmu ? &(*dmu)[k] : nullptr) * laser.direction;
      fit.A.row(k) << P.x(), P.y(), S(1);
      fit.z(k) = P.z();
    }
    return fit;
  }

  template <class S>
  VecX<S> value(const ImagePoints<S>& p) const {
    const PlaneFit<S> fit = plane_fit<S>(p, nullptr);
    const Mat3<S> M = fit.A.transpose() * fit.A;
    return VecX<S>(M.inverse() * (fit.A.transpose() * fit.z));
  }

  // d theta = M^-1 (dA' r + A'(dz - dA theta)), r = z - A theta; spot k moves by u_k d mu_k.
  template <class S>
  MatX<S> jacobian(const ImagePoints<S>& p) const {
    std::vector<Vec2<S>> dmu;
    const PlaneFit<S> fit = plane_fit<S>(p, &dmu);
    const int n = int(p.size());
    const auto& A = fit.A;
    const VecX<S>& z = fit.z;
    const Mat3<S> Minv = (A.transpose() * A).inverse();
    const Vec3<S> theta = Minv * (A.transpose() * z);
    const VecX<S> r = z - A * theta;
    MatX<S> J = MatX<S>::Zero(3, 2 * n);
    for (int k = 0; k < n; ++k) {
      const Vec3<S> u = model_sensor[k].direction.cast<S>();
      const Vec3<S> dA_row(u.x(), u.y(), S(0));
      const Vec3<S> dtheta_dmu =
          Minv * (dA_row * r(k) +
                  Vec3<S>(A.row(k).transpose()) * (u.z() - u.x() * theta(0) - u.y() * theta(1)));
      J.col(2 * k) = dtheta_dmu * dmu[k].x();
      J.col(2 * k + 1) = dtheta_dmu * dmu[k].y();
    }
    return J;
  }
};

}  // namespace slvs::inline model
