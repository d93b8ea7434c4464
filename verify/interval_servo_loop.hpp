// The reduced planar closed loop as templates over the scalar type (interval_servo.hpp states
// the formulas): shared by the certifier's evaluation (interval_servo.cpp: double, autodiff,
// FastInterval, Taylor models) and the independent checker's (checker/check_servo.cpp: MPFI
// intervals and their autodiff). Internal header of the analysis library.
//
// A scalar type S used here needs, besides + - * / and sqrt: mid_of(S) (a double inside),
// sq(S), atan_t(S) (a rigorous enclosure for interval types) and, for intervals, S::whole()
// and mark_undefined_for(S) (sets the arithmetic's undefined flag),
// found by argument-dependent lookup (declare them in S's namespace).
#pragma once

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include <cmath>
#include <concepts>
#include <functional>
#include <type_traits>
#include <variant>
#include <vector>

#include <slvs/servo/servo_system.hpp>

namespace slvs::inline verify::servo_loop {

constexpr int kMaxDim = 8;  // 3 states + at most 5 parameters
using D8 = Eigen::AutoDiffScalar<Eigen::Matrix<double, kMaxDim, 1>>;

template <class T>
struct is_ad : std::false_type {};
template <class D>
struct is_ad<Eigen::AutoDiffScalar<D>> : std::true_type {};

inline double mid_of(double v) {
  return v;
}
inline double sq(double v) {
  return v * v;
}
inline double atan_t(double x) {
  return std::atan(x);
}

template <class D>
void mark_undefined_for(const Eigen::AutoDiffScalar<D>& v) {
  mark_undefined_for(v.value());
}

template <class D>
double mid_of(const Eigen::AutoDiffScalar<D>& v) {
  return mid_of(v.value());
}

template <class D>
Eigen::AutoDiffScalar<D> sq(const Eigen::AutoDiffScalar<D>& v) {
  return Eigen::AutoDiffScalar<D>(sq(v.value()), v.derivatives() * (v.value() * 2.0));
}

template <class D>
Eigen::AutoDiffScalar<D> atan_t(const Eigen::AutoDiffScalar<D>& a) {
  using Real = typename Eigen::AutoDiffScalar<D>::Real;
  const Real one(1.0);
  return Eigen::AutoDiffScalar<D>(atan_t(a.value()), a.derivatives() / (one + sq(a.value())));
}

// ---- the loop, templated -------------------------------------------------------------------

template <class T>
struct LoopParams {
  T sx, sy, du, dv, gain;
};

struct Constants {
  double fx = 0, fy = 0, u0 = 0, v0 = 0;
  double width = 0, height = 0;
  LaserSensor<double> true_sensor, model_sensor;
  Eigen::Matrix3d hand_eye = Eigen::Matrix3d::Identity();
  bool plane_dof = true;
  InteractionChoice interaction = InteractionChoice::kDesired;
  bool taught = true;
  bool area_angles = false;
  double area_sign = 1.0;        // sign of the cross' signed double area at the desired points
  double model_area_star = 1.0;  // a* of area_angles with s* from the model
  Eigen::Vector3d x_desired = Eigen::Vector3d::Zero();
  int n_e = 0;
  const LaserFeatureSet* features = nullptr;
  Eigen::VectorXd s_star_model;
  MatX6<double> L_star_model;
};

// The constants of the loop for a built system (build_servo_system; `system` must outlive the
// result, which points to its feature set). Throws ServoError when area_angles has a zero area
// at the desired pose.
inline Constants loop_constants(const ServoSystem& system, InteractionChoice interaction,
                                bool taught) {
  Constants c;
  c.fx = system.model_camera.fx, c.fy = system.model_camera.fy;
  c.u0 = system.model_camera.u0, c.v0 = system.model_camera.v0;
  c.width = system.model_camera.width, c.height = system.model_camera.height;
  c.true_sensor = system.true_sensor;
  c.model_sensor = system.model_sensor;
  c.hand_eye = system.hand_eye;
  c.plane_dof = system.plane_dof_only;
  c.interaction = interaction;
  c.taught = taught;
  c.features = &system.features;
  c.area_angles = std::holds_alternative<AreaAnglesFeatures>(system.features);
  const PlaneDepth<double> xd = plane_in_camera(system, system.desired_pose);
  c.x_desired = Eigen::Vector3d(xd.alpha, xd.beta, xd.gamma);
  c.n_e = int(system.s_star.size());
  c.s_star_model = system.s_star;
  c.L_star_model = system.L_star;
  if (c.area_angles) {
    const ImagePoints<double>& d = system.desired_points;
    const double cr = cross2<double>(d[0] - d[2], d[1] - d[3]);
    if (cr == 0.0) throw ServoError("task.features: area_angles: zero area at the desired pose");
    c.area_sign = cr > 0 ? 1.0 : -1.0;
    c.model_area_star = std::get<AreaAnglesFeatures>(system.features).reference_area;
  }
  return c;
}

// Validity margins (> 0 iff valid) with the factor that normalises them for the double margin.
template <class T>
struct Margins {
  std::vector<T> value;
  std::vector<double> scale;
  void add(const T& v, double s) {
    value.push_back(v);
    scale.push_back(s);
  }
};

template <class T>
ImagePoints<T> measure(const Constants& c, const Vec3<T>& x, const LoopParams<T>& p,
                       Margins<T>* margins) {
  const T& a = x(0);
  const T& b = x(1);
  const T& g = x(2);
  ImagePoints<T> measured;
  measured.reserve(c.true_sensor.size());
  const T norm2 = T(1.0) + sq(a) + sq(b);
  for (const Laser<double>& laser : c.true_sensor) {
    const Eigen::Vector3d& O = laser.origin;
    const Eigen::Vector3d& u = laser.direction;
    const T den = T(u.z()) - a * u.x() - b * u.y();
    const T num = a * O.x() + b * O.y() + g - T(O.z());
    T mu = num / den;
    const T X = T(O.x()) + mu * u.x(), Y = T(O.y()) + mu * u.y(), Z = T(O.z()) + mu * u.z();
    T xn = X / Z, yn = Y / Z;
    Vec2<T> m(p.sx * xn + p.du / c.fx, p.sy * yn + p.dv / c.fy);
    measured.push_back(m);
    if (margins) {
      const T U = T(c.u0) + p.du + (p.sx * c.fx) * xn;
      const T V = T(c.v0) + p.dv + (p.sy * c.fy) * yn;
      T ms[7] = {mu, Z, U, T(c.width) - U, V, T(c.height) - V,
                 // |n . u| = |den| / sqrt(1 + a^2 + b^2) > 1e-6 (relative safety 1e-6).
                 sq(den) - norm2 * (kGrazingIncidence * kGrazingIncidence * (1.0 + 1e-6))};
      const double scale[7] = {1e3, 1e3, 1.0, 1.0, 1.0, 1.0, 1e3};
      for (int i = 0; i < 7; ++i) {
        margins->add(ms[i], scale[i]);
      }
    }
  }
  return measured;
}

template <class T>
T signed_area(const Constants& c, const ImagePoints<T>& p) {
  const Vec2<T> d1 = p[0] - p[2], d2 = p[1] - p[3];
  return T(c.area_sign) * (d1.x() * d2.y() - d1.y() * d2.x()) / T(2.0);
}

// area_angles with a* as a scalar of the evaluation (taught: a*(p)) and |area| = the signed
// area with its desired sign.
template <class T>
VecX<T> area_angles_value(const Constants& c, const ImagePoints<T>& p, const T& a_star) {
  using std::sqrt;
  const T a = signed_area(c, p);
  const T ai = (T(1.0) / p[0].x() + T(1.0) / p[2].x()) / T(2.0);
  const T bi = (T(1.0) / p[1].y() + T(1.0) / p[3].y()) / T(2.0);
  VecX<T> s(3);
  s << sqrt(a_star / a), atan_t(ai), atan_t(bi);
  return s;
}

template <class T>
MatX<T> area_angles_jacobian(const Constants& c, const ImagePoints<T>& p, const T& a_star) {
  using std::sqrt;
  const Vec2<T> d1 = p[0] - p[2], d2 = p[1] - p[3];
  const T a = signed_area(c, p);
  const T k = -sqrt(a_star) / (T(2.0) * a * sqrt(a)) * T(c.area_sign) / T(2.0);
  MatX<T> J = MatX<T>::Zero(3, 8);
  const Vec2<T> g1(d2.y(), -d2.x()), g2(-d1.y(), d1.x());
  add_point_gradient<T>(J, 0, 0, k * g1);
  add_point_gradient<T>(J, 0, 2, -k * g1);
  add_point_gradient<T>(J, 0, 1, k * g2);
  add_point_gradient<T>(J, 0, 3, -k * g2);
  const T ai = (T(1.0) / p[0].x() + T(1.0) / p[2].x()) / T(2.0);
  const T bi = (T(1.0) / p[1].y() + T(1.0) / p[3].y()) / T(2.0);
  const T ka = T(1.0) / (T(1.0) + sq(ai)), kb = T(1.0) / (T(1.0) + sq(bi));
  J(1, 0) = -ka / (T(2.0) * sq(p[0].x()));
  J(1, 4) = -ka / (T(2.0) * sq(p[2].x()));
  J(2, 3) = -kb / (T(2.0) * sq(p[1].y()));
  J(2, 7) = -kb / (T(2.0) * sq(p[3].y()));
  return J;
}

// area_angles() for the area_angles set (a* a scalar of the evaluation), other(f) for the others.
template <class R, class AreaAngles, class Other>
R on_feature_set(const Constants& c, const AreaAngles& area_angles, const Other& other) {
  return std::visit(
      [&](const auto& f) -> R {
        if constexpr (std::is_same_v<std::decay_t<decltype(f)>, AreaAnglesFeatures>)
          return area_angles();
        else
          return other(f);
      },
      *c.features);
}

template <class T>
VecX<T> feature_values(const Constants& c, const ImagePoints<T>& p, const T& a_star) {
  return on_feature_set<VecX<T>>(
      c, [&] { return area_angles_value<T>(c, p, a_star); },
      [&](const auto& f) { return f.template value<T>(p); });
}

template <class T>
MatX<T> feature_jacobians(const Constants& c, const ImagePoints<T>& p, const T& a_star) {
  return on_feature_set<MatX<T>>(
      c, [&] { return area_angles_jacobian<T>(c, p, a_star); },
      [&](const auto& f) { return f.template jacobian<T>(p); });
}

// The controller's L_hat at measured points (model_interaction's construction: triangulation on
// the model lasers, least-squares plane, spot interaction matrices with its normal, feature
// Jacobian).
template <class T>
MatX6<T> model_lhat(const Constants& c, const ImagePoints<T>& measured, const T& a_star) {
  const VecX<T> theta = Plane3dFeatures{c.model_sensor}.value<T>(measured);
  const Plane<T> plane = plane_normal_form(PlaneDepth<T>{theta(0), theta(1), theta(2)});
  std::vector<Mat26<T>> Lx;
  for (std::size_t k = 0; k < measured.size(); ++k) {
    const Laser<T> laser = c.model_sensor[k].template cast<T>();
    const T mu = triangulate_on_laser(laser, measured[k]);
    const Vec3<T> P = laser.origin + mu * laser.direction;
    Lx.push_back(spot_image_interaction(laser, P, plane.n));
  }
  const MatX<T> J = feature_jacobians<T>(c, measured, a_star);
  return J * stacked_point_interaction(Lx);
}

template <class T>
T make_whole() {
  if constexpr (is_ad<T>::value)
    return T(make_whole<typename T::Real>());
  else
    return T::whole();
}

// A X = B. Double scalars: partial-pivoting LU. Intervals: Gaussian elimination without pivoting
// on Y A X = Y B, Y the inverse of the midpoint of A (no pivot choice depends on a comparison of
// intervals; a pivot that may vanish makes the division undefined).
template <class T>
MatX<T> solve(const MatX<T>& A, const MatX<T>& B) {
  const int n = int(A.rows()), r = int(B.cols());
  if constexpr (std::is_same_v<T, double> || std::is_same_v<T, D8>) {
    return A.partialPivLu().solve(B);
  } else {
    Eigen::MatrixXd Am(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) Am(i, j) = mid_of(A(i, j));
    Eigen::FullPivLU<Eigen::MatrixXd> lu(Am);
    MatX<T> X(n, r);
    if (!lu.isInvertible() || !Am.allFinite()) {
      mark_undefined_for(A(0, 0));  // a singular midpoint matrix
      X.setConstant(make_whole<T>());
      return X;
    }
    const Eigen::MatrixXd Y = lu.inverse();
    // W = Y [A B], then elimination on W's first n columns, carried to the last r.
    MatX<T> W(n, n + r);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n + r; ++j) {
        T s(0.0);
        for (int k = 0; k < n; ++k) s += (j < n ? A(k, j) : B(k, j - n)) * Y(i, k);
        W(i, j) = s;
      }
    }
    for (int k = 0; k < n; ++k) {
      for (int i = k + 1; i < n; ++i) {
        const T factor = W(i, k) / W(k, k);
        for (int j = k + 1; j < n + r; ++j) W(i, j) -= factor * W(k, j);
      }
    }
    for (int k = n - 1; k >= 0; --k) {
      for (int j = 0; j < r; ++j) {
        T s = W(k, n + j);
        for (int l = k + 1; l < n; ++l) s -= W(k, l) * X(l, j);
        X(k, j) = s / W(k, k);
      }
    }
    return X;
  }
}

// The map from a right-hand side to the applied screw: v_applied = -gain R_he L^+ rhs, rhs n_e x r
// (the identity gives the matrix of the map).
template <class T>
MatX<T> applied_screw(const Constants& c, const MatX6<T>& L, const MatX<T>& rhs, const T& gain) {
  const int ne = int(L.rows()), r = int(rhs.cols());
  MatX<T> v6 = MatX<T>::Zero(6, r);
  if (c.plane_dof) {
    MatX<T> L3(ne, 3);
    for (int j = 0; j < 3; ++j) L3.col(j) = L.col(kPlaneDofIndex[j]);
    const MatX<T> v3 = ne == 3
                           ? solve<T>(L3, rhs)
                           : solve<T>(MatX<T>(L3.transpose() * L3), MatX<T>(L3.transpose() * rhs));
    for (int j = 0; j < 3; ++j) v6.row(kPlaneDofIndex[j]) = v3.row(j);
  } else {
    const MatX<T> Lx(L);
    if (ne >= 6)
      v6 = solve<T>(MatX<T>(Lx.transpose() * Lx), MatX<T>(Lx.transpose() * rhs));
    else
      v6 = Lx.transpose() * solve<T>(MatX<T>(Lx * Lx.transpose()), rhs);
  }
  MatX<T> out(6, r);
  for (int j = 0; j < r; ++j) {
    for (int i = 0; i < 3; ++i) {
      T lin(0.0), ang(0.0);
      for (int k = 0; k < 3; ++k) {
        lin += v6(k, j) * c.hand_eye(i, k);
        ang += v6(3 + k, j) * c.hand_eye(i, k);
      }
      out(i, j) = -gain * lin;
      out(3 + i, j) = -gain * ang;
    }
  }
  return out;
}

// Work that depends on p only: s*, a*, and for L* the matrix G with v_applied = G e.
template <class T>
struct StageA {
  VecX<T> s_star;
  T a_star = T(1.0);
  MatX6<T> L_star;
  MatX<T> G;
  T gain = T(1.0);
  Margins<T> margins;  // validity of the desired spots (taught)
};

// Every scalar of stage A, in a fixed order (the same for every scalar type).
template <class T>
std::vector<T*> stage_scalars(StageA<T>& A) {
  std::vector<T*> out;
  for (int i = 0; i < A.s_star.size(); ++i) out.push_back(&A.s_star(i));
  out.push_back(&A.a_star);
  for (int i = 0; i < A.L_star.rows(); ++i)
    for (int j = 0; j < A.L_star.cols(); ++j) out.push_back(&A.L_star(i, j));
  for (int i = 0; i < A.G.rows(); ++i)
    for (int j = 0; j < A.G.cols(); ++j) out.push_back(&A.G(i, j));
  out.push_back(&A.gain);
  for (T& v : A.margins.value) out.push_back(&v);
  return out;
}

template <class T>
StageA<T> stage_a(const Constants& c, const LoopParams<T>& p) {
  StageA<T> A;
  A.gain = p.gain;
  if (c.taught) {
    const Vec3<T> xd(T(c.x_desired(0)), T(c.x_desired(1)), T(c.x_desired(2)));
    const ImagePoints<T> desired = measure(c, xd, p, &A.margins);
    if (c.area_angles) {
      A.a_star = signed_area(c, desired);
      A.margins.add(A.a_star, 1e4);
    }
    A.s_star = feature_values<T>(c, desired, A.a_star);
    if (c.interaction != InteractionChoice::kCurrent) {
      A.L_star = model_lhat<T>(c, desired, A.a_star);
    }
  } else {
    A.s_star = c.s_star_model.template cast<T>();
    A.a_star = T(c.model_area_star);
    A.L_star = c.L_star_model.template cast<T>();
  }
  if (c.interaction == InteractionChoice::kDesired) {
    A.G = applied_screw<T>(c, A.L_star, MatX<T>::Identity(c.n_e, c.n_e), p.gain);
  }
  return A;
}

template <class T>
struct LoopValue {
  Vec3<T> f;
  VecX<T> e;
  Margins<T> margins;
};

// e -> a tighter enclosure of e (the slope form of taught s*), or nothing.
template <class T>
using Tightener = std::function<void(VecX<T>&)>;

template <class T>
void evaluate_loop(const Constants& c, const Vec3<T>& x, const LoopParams<T>& p, const StageA<T>& A,
                   const Tightener<T>* tighten, LoopValue<T>& out) {
  const ImagePoints<T> measured = measure(c, x, p, &out.margins);
  if (c.area_angles) {
    T area = signed_area(c, measured);
    out.margins.add(area, 1e4);
  }
  VecX<T> s = feature_values<T>(c, measured, A.a_star);
  VecX<T> e = s - A.s_star;
  if (tighten && *tighten) (*tighten)(e);
  Vec6<T> v;
  switch (c.interaction) {
    case InteractionChoice::kDesired:
      v = A.G * e;
      break;
    case InteractionChoice::kCurrent: {
      MatX6<T> L = model_lhat<T>(c, measured, A.a_star);
      v = applied_screw<T>(c, L, MatX<T>(e), p.gain);
      break;
    }
    case InteractionChoice::kMean: {
      MatX6<T> L = (model_lhat<T>(c, measured, A.a_star) + A.L_star) * T(0.5);
      v = applied_screw<T>(c, L, MatX<T>(e), p.gain);
      break;
    }
  }
  out.f = plane_depth_interaction(PlaneDepth<T>{x(0), x(1), x(2)}) * v;
  out.e = std::move(e);
}

// Errors of the slots of LoopParams.
constexpr int kSlots = 5;

}  // namespace slvs::inline verify::servo_loop
