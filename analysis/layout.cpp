#include <slvs/analysis/layout.hpp>

#include <Eigen/SVD>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include <slvs/analysis/equilibrium.hpp>
#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/servo/simulate.hpp>

namespace slvs::inline analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNotFormed = 10.0;              // constraint value of a spot that is not formed
constexpr double kPixelScale = 100.0;            // image and separation constraints, px
constexpr double kSkipExpensiveViolation = 1.0;  // see evaluate()
constexpr std::array<double, kLayoutObjectiveCount> kTermCap = {1.0, 1.0, 1e4, 90.0, 2.0};

[[noreturn]] void fail(const std::string& key, const std::string& message) {
  throw LayoutError(key + ": " + message);
}

void require(bool ok, const std::string& key, const std::string& rule, double value) {
  if (!ok) fail(key, "must be " + rule + ", got " + layout_number_text(value));
}

Eigen::Vector3d direction_from_angles(double wx, double wy) {
  const double t = std::hypot(wx, wy);
  const double sinc = t < 1e-8 ? 1.0 - t * t / 6.0 : std::sin(t) / t;
  return Eigen::Vector3d(sinc * wx, sinc * wy, std::cos(t)).normalized();
}

Eigen::Matrix3d rotation_z(double angle) {
  Eigen::Matrix3d R;
  R << std::cos(angle), -std::sin(angle), 0, std::sin(angle), std::cos(angle), 0, 0, 0, 1;
  return R;
}

double tilt_of(const Eigen::Vector3d& u) {
  return std::atan2(u.head<2>().norm(), u.z());
}

Eigen::Vector3d rotation_deg_of(const Eigen::Matrix3d& R) {
  return so3_log<double>(R) / kDegToRad;
}

PlaneDepth<double> tilted_plane(double depth, double tilt_deg, double azimuth_deg) {
  const double t = std::tan(tilt_deg * kDegToRad);
  return {t * std::cos(azimuth_deg * kDegToRad), t * std::sin(azimuth_deg * kDegToRad), depth};
}

LaserFeatureSet make_features(FeatureSetKind kind, const LaserSensor<double>& sensor,
                              const Scenario& s) {
  if (kind == FeatureSetKind::kPlane3d) return Plane3dFeatures{sensor};
  return s.task.point_coordinates == PointCoordinates::kEpipolar ? PointFeatures::epipolar(sensor)
                                                                 : PointFeatures::xy();
}

Scenario with_sensor(const Scenario& base, const LaserSensor<double>& sensor,
                     FeatureSetKind features) {
  Scenario s = base;
  s.sensor.layout = SensorLayout::kExplicit;
  s.sensor.lasers.clear();
  for (const auto& l : sensor) s.sensor.lasers.push_back({l.origin, l.direction});
  s.task.features = features;
  if (!s.errors.lasers.empty() && s.errors.lasers.size() != sensor.size()) s.errors.lasers.clear();
  return s;
}

// Equilibrium tilt under one error sample: tilt vector (alpha, beta) of the plane at the root
// and |tilt| in degrees; nullopt when there is no root (or the system cannot be built).
struct TiltSample {
  bool ok = false;
  Eigen::Vector2d w = Eigen::Vector2d::Zero();
  double tilt_deg = 90.0;
};

TiltSample equilibrium_tilt(const Scenario& s) {
  TiltSample t;
  try {
    const ServoSystem sys = build_servo_system(s);
    EquilibriumOptions o;
    o.start_from_simulation = false;
    const EquilibriumResult eq = find_equilibrium(sys, o);
    if (!eq.found || !std::isfinite(eq.tilt_deg)) return t;
    t.ok = true;
    t.w = Eigen::Vector2d(eq.plane.alpha, eq.plane.beta);
    t.tilt_deg = std::abs(eq.tilt_deg);
  } catch (const std::exception&) {
    t.ok = false;
  }
  return t;
}

// One axis of the error box: a signed change of the scenario's errors.
struct BoxAxis {
  std::string name;
  std::function<void(ErrorsConfig&, double)> apply;  // sign = +1 or -1
};

std::vector<BoxAxis> box_axes(const LayoutProblem& p) {
  std::vector<BoxAxis> axes;
  const char* xyz[3] = {"[0]", "[1]", "[2]"};
  if (p.box_rotation_deg > 0)
    for (int i = 0; i < 3; ++i)
      axes.push_back({std::string("sensor_rotation_deg") + xyz[i],
                      [i, a = p.box_rotation_deg](ErrorsConfig& e, double s) {
                        e.sensor_rotation_deg(i) += s * a;
                      }});
  if (p.box_translation > 0)
    for (int i = 0; i < 3; ++i)
      axes.push_back({std::string("sensor_translation") + xyz[i],
                      [i, t = p.box_translation](ErrorsConfig& e, double s) {
                        e.sensor_translation(i) += s * t;
                      }});
  if (p.box_focal > 0)
    axes.push_back({"fx_scale=fy_scale", [f = p.box_focal](ErrorsConfig& e, double s) {
                      e.fx_scale *= 1.0 + s * f;
                      e.fy_scale *= 1.0 + s * f;
                    }});
  if (p.box_principal_px > 0) {
    axes.push_back({"u0_offset",
                    [q = p.box_principal_px](ErrorsConfig& e, double s) { e.u0_offset += s * q; }});
    axes.push_back({"v0_offset",
                    [q = p.box_principal_px](ErrorsConfig& e, double s) { e.v0_offset += s * q; }});
  }
  return axes;
}

}  // namespace

std::string layout_number_text(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

LayoutEvaluator::LayoutEvaluator(LayoutProblem problem) : problem_(std::move(problem)) {
  const LayoutProblem& p = problem_;
  const Scenario& s = p.scenario;
  if (s.surface.type != SurfaceType::kPlane)
    fail("surface.type", std::string("layout optimisation needs a plane, got \"") +
                             to_string(s.surface.type) + "\"");
  if (p.features != FeatureSetKind::kPlane3d && p.features != FeatureSetKind::kPoints)
    fail("features", std::string("a general layout needs plane3d or points, got \"") +
                         to_string(p.features) + "\" (it needs the cross)");
  require(p.lasers >= 3 && p.lasers <= 8, "lasers", "between 3 and 8", p.lasers);
  if (p.objectives.empty()) fail("objective", "give at least one objective");
  for (std::size_t i = 0; i < p.objectives.size(); ++i) {
    const auto& o = p.objectives[i];
    require(std::isfinite(o.weight) && o.weight > 0,
            std::string("objective ") + to_string(o.objective) + " weight", "> 0", o.weight);
    for (std::size_t j = 0; j < i; ++j)
      if (p.objectives[j].objective == o.objective)
        fail("objective", std::string(to_string(o.objective)) + " given twice");
    weights_[int(o.objective)] = o.weight;
  }
  auto finite_pos = [](double v) { return std::isfinite(v) && v > 0; };
  auto finite_nonneg = [](double v) { return std::isfinite(v) && v >= 0; };
  require(finite_pos(p.mount_radius), "mount_radius", "> 0", p.mount_radius);
  require(std::isfinite(p.mount_z), "mount_z", "finite", p.mount_z);
  require(finite_pos(p.max_tilt_deg) && p.max_tilt_deg <= 60, "max_tilt_deg", "in (0, 60]",
          p.max_tilt_deg);
  require(finite_pos(p.min_depth), "min_depth", "> 0", p.min_depth);
  require(std::isfinite(p.max_depth) && p.max_depth >= p.min_depth, "max_depth", ">= min_depth",
          p.max_depth);
  require(finite_nonneg(p.plane_tilt_deg) && p.plane_tilt_deg <= 60, "plane_tilt_deg", "in [0, 60]",
          p.plane_tilt_deg);
  require(p.tilt_azimuths >= 1 && p.tilt_azimuths <= 360, "tilt_azimuths", "in [1, 360]",
          p.tilt_azimuths);
  require(finite_nonneg(p.image_margin_px), "image_margin_px", ">= 0", p.image_margin_px);
  require(finite_nonneg(p.min_separation_px), "min_separation_px", ">= 0", p.min_separation_px);
  require(finite_nonneg(p.min_origin_separation), "min_origin_separation", ">= 0",
          p.min_origin_separation);
  require(finite_pos(p.noise_px), "noise_px", "> 0", p.noise_px);
  require(finite_nonneg(p.box_rotation_deg), "box_rotation_deg", ">= 0", p.box_rotation_deg);
  require(finite_nonneg(p.box_translation), "box_translation", ">= 0", p.box_translation);
  require(finite_nonneg(p.box_focal) && p.box_focal < 0.5, "box_focal", "in [0, 0.5)", p.box_focal);
  require(finite_nonneg(p.box_principal_px), "box_principal_px", ">= 0", p.box_principal_px);
  require(finite_nonneg(p.convergence_tilt_deg) && p.convergence_tilt_deg <= 60,
          "convergence_tilt_deg", "in [0, 60]", p.convergence_tilt_deg);
  require(p.convergence_azimuths >= 1 && p.convergence_azimuths <= 360, "convergence_azimuths",
          "in [1, 360]", p.convergence_azimuths);
  require(finite_pos(p.convergence_time_constants), "convergence_time_constants", "> 0",
          p.convergence_time_constants);

  camera_.fx = s.camera.fx, camera_.fy = s.camera.fy, camera_.u0 = s.camera.u0;
  camera_.v0 = s.camera.v0, camera_.k1 = s.camera.k1, camera_.k2 = s.camera.k2;
  camera_.width = s.camera.width, camera_.height = s.camera.height;

  // Desired pose: the scenario's, else facing the plane at Z* where the initial axis meets it
  // (the rule of build_servo_system).
  const Pose<double> start =
      pose_from_position_rotation_deg<double>(s.task.initial_position, s.task.initial_rotation_deg);
  const Plane<double> world = plane_through<double>(s.surface.point, s.surface.normal);
  if (s.task.desired_position && s.task.desired_rotation_deg) {
    desired_pose_ = pose_from_position_rotation_deg<double>(*s.task.desired_position,
                                                            *s.task.desired_rotation_deg);
  } else {
    const Eigen::Vector3d z0 = start.R.col(2);
    const RayHit<double> hit = intersect(world, start.p, z0);
    if (hit.status != RayHitStatus::kHit)
      fail("task.initial_rotation_deg", "the initial optical axis does not meet the plane");
    const Eigen::Vector3d P = start.p + hit.mu * z0;
    Eigen::Vector3d n = world.n;
    if (n.dot(start.p - P) < 0) n = -n;
    const Eigen::Vector3d z = -n;
    Eigen::Vector3d x = start.R.col(0) - z * z.dot(start.R.col(0));
    if (x.norm() < 1e-9) x = start.R.col(1).cross(z);
    x.normalize();
    desired_pose_.R.col(0) = x;
    desired_pose_.R.col(1) = z.cross(x);
    desired_pose_.R.col(2) = z;
    desired_pose_.p = P + n * s.task.desired_depth;
  }
  base_ = s;
  base_.task.desired_position = desired_pose_.p;
  base_.task.desired_rotation_deg = rotation_deg_of(desired_pose_.R);
  base_.task.initial_position = desired_pose_.p;
  base_.task.initial_rotation_deg = *base_.task.desired_rotation_deg;

  // Constraint samples.
  const double Zs = s.task.desired_depth;
  std::vector<double> depths = {p.min_depth, p.max_depth};
  if (std::abs(Zs - p.min_depth) > 1e-12 && std::abs(Zs - p.max_depth) > 1e-12)
    depths.push_back(Zs);
  std::sort(depths.begin(), depths.end());
  depths.erase(std::unique(depths.begin(), depths.end()), depths.end());
  for (const double Z : depths) {
    samples_.push_back({tilted_plane(Z, 0.0, 0.0), Z == Zs
                                                       ? std::string("desired")
                                                       : "Z=" + layout_number_text(Z) + " tilt=0"});
    if (p.plane_tilt_deg > 0)
      for (int a = 0; a < p.tilt_azimuths; ++a) {
        const double az = 360.0 * a / p.tilt_azimuths;
        samples_.push_back({tilted_plane(Z, p.plane_tilt_deg, az),
                            "Z=" + layout_number_text(Z) +
                                " tilt=" + layout_number_text(p.plane_tilt_deg) +
                                " az=" + layout_number_text(az)});
      }
  }
  samples_.push_back({plane_depth_form(world.pulled_back(start)), "initial pose"});
}

int LayoutEvaluator::dimension() const {
  return problem_.symmetric ? 4 : 4 * problem_.lasers;
}

int LayoutEvaluator::constraint_count() const {
  const int n = problem_.lasers, pairs = n * (n - 1) / 2;
  const int per_laser = problem_.symmetric ? 1 : n;
  return n + pairs + 2 * per_laser + (problem_.min_origin_separation > 0 ? pairs : 0);
}

LaserSensor<double> LayoutEvaluator::decode(const std::vector<double>& z) const {
  const LayoutProblem& p = problem_;
  if (int(z.size()) != dimension())
    throw LayoutError("decode: design vector of size " + std::to_string(z.size()) + ", expected " +
                      std::to_string(dimension()));
  const double tmax = p.max_tilt_deg * kDegToRad;
  auto laser = [&](int i) {
    return Laser<double>{
        Eigen::Vector3d(p.mount_radius * z[4 * i], p.mount_radius * z[4 * i + 1], p.mount_z),
        direction_from_angles(tmax * z[4 * i + 2], tmax * z[4 * i + 3])};
  };
  LaserSensor<double> sensor;
  if (!p.symmetric) {
    for (int k = 0; k < p.lasers; ++k) sensor.push_back(laser(k));
    return sensor;
  }
  const Laser<double> l0 = laser(0);
  for (int k = 0; k < p.lasers; ++k) {
    const Eigen::Matrix3d R = rotation_z(2 * kPi * k / p.lasers);
    sensor.push_back({R * l0.origin, (R * l0.direction).normalized()});
  }
  return sensor;
}

std::vector<double> LayoutEvaluator::encode(const LaserSensor<double>& sensor) const {
  const LayoutProblem& p = problem_;
  const int count = p.symmetric ? 1 : p.lasers;
  if (int(sensor.size()) < count)
    throw LayoutError("encode: the sensor has " + std::to_string(sensor.size()) +
                      " lasers, expected " + std::to_string(p.lasers));
  const double tmax = p.max_tilt_deg * kDegToRad;
  std::vector<double> z;
  auto clamp = [](double v) { return std::clamp(v, -1.0, 1.0); };
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector3d u = sensor[k].direction.normalized();
    Eigen::Vector3d O = sensor[k].origin;
    if (std::abs(u.z()) > 1e-12) O += u * ((p.mount_z - O.z()) / u.z());  // slide onto the mount
    const double t = tilt_of(u), r = u.head<2>().norm();
    const Eigen::Vector2d w =
        r > 0 ? Eigen::Vector2d(u.head<2>() * (t / r)) : Eigen::Vector2d(0, 0);
    z.push_back(clamp(O.x() / p.mount_radius));
    z.push_back(clamp(O.y() / p.mount_radius));
    z.push_back(clamp(w.x() / tmax));
    z.push_back(clamp(w.y() / tmax));
  }
  return z;
}

Scenario LayoutEvaluator::scenario_with(const LaserSensor<double>& sensor) const {
  return with_sensor(problem_.scenario, sensor, problem_.features);
}

LaserSensor<double> LayoutEvaluator::sensor_of(const Scenario& scenario) {
  if (scenario.sensor.layout != SensorLayout::kExplicit)
    return slvs::nominal_cross(scenario.sensor.half_width);
  LaserSensor<double> sensor;
  for (const auto& l : scenario.sensor.lasers) sensor.push_back({l.origin, l.direction});
  return sensor;
}

LaserSensor<double> LayoutEvaluator::nominal_cross() const {
  return slvs::nominal_cross(problem_.scenario.sensor.half_width);
}

LaserSensor<double> LayoutEvaluator::regular_polygon() const {
  const double L = problem_.scenario.sensor.half_width;
  if (problem_.lasers == 4) return slvs::nominal_cross(L);
  LaserSensor<double> sensor;
  for (int k = 0; k < problem_.lasers; ++k) {
    const double a = 2 * kPi * k / problem_.lasers;
    sensor.push_back({Eigen::Vector3d(L * std::cos(a), L * std::sin(a), problem_.mount_z),
                      Eigen::Vector3d::UnitZ()});
  }
  return sensor;
}

LayoutEvaluation LayoutEvaluator::evaluate(const LaserSensor<double>& sensor, bool all_terms,
                                           bool spots) const {
  const LayoutProblem& p = problem_;
  const Scenario& s = p.scenario;
  const int n = int(sensor.size());
  if (n < 3) throw LayoutError("evaluate: at least 3 lasers are needed");
  LayoutEvaluation ev;
  ev.terms.fill(kNaN);

  // Constraints on the sample planes (nominal camera and sensor).
  std::vector<double> worst_border(n, kInf);
  std::vector<bool> formed_everywhere(n, true);
  std::vector<double> worst_gap(std::size_t(n * n), kInf);
  for (const LayoutSample& sample : samples_) {
    const Surface<double> surface(plane_normal_form(sample.plane));
    std::vector<std::optional<Eigen::Vector2d>> px(n);
    for (int k = 0; k < n; ++k) {
      const Spot<double> spot = cast_spot(sensor[k], surface, camera_);
      if (spot.status == SpotStatus::kVisible || spot.status == SpotStatus::kOutsideImage) {
        px[k] = spot.pixel;
        worst_border[k] = std::min(worst_border[k], camera_.border_margin(spot.pixel));
      } else {
        formed_everywhere[k] = false;
      }
    }
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        if (px[i] && px[j])
          worst_gap[i * n + j] = std::min(worst_gap[i * n + j], (*px[i] - *px[j]).norm());
    if (spots) ev.spots.push_back({sample.label, px});
  }
  ev.image_margin_px = kInf;
  for (int k = 0; k < n; ++k) {
    ev.constraints.push_back(
        formed_everywhere[k] ? (p.image_margin_px - worst_border[k]) / kPixelScale : kNotFormed);
    ev.image_margin_px =
        std::min(ev.image_margin_px, formed_everywhere[k] ? worst_border[k] : -kInf);
  }
  ev.min_separation_px = kInf;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const bool ok = formed_everywhere[i] && formed_everywhere[j];
      const double gap = ok ? worst_gap[i * n + j] : 0.0;
      ev.constraints.push_back(ok ? (p.min_separation_px - gap) / kPixelScale : kNotFormed);
      ev.min_separation_px = std::min(ev.min_separation_px, gap);
    }
  const double tmax = p.max_tilt_deg * kDegToRad;
  std::vector<double> mount, cone;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d u = sensor[k].direction.normalized();
    Eigen::Vector3d O = sensor[k].origin;
    if (std::abs(u.z()) > 1e-12) O += u * ((p.mount_z - O.z()) / u.z());
    const double r = O.head<2>().norm(), t = tilt_of(u);
    mount.push_back(r * r / (p.mount_radius * p.mount_radius) - 1.0);
    cone.push_back(t * t / (tmax * tmax) - 1.0);
    ev.max_origin_radius = std::max(ev.max_origin_radius, r);
    ev.max_direction_tilt_deg = std::max(ev.max_direction_tilt_deg, t / kDegToRad);
  }
  if (p.symmetric) {
    ev.constraints.push_back(*std::max_element(mount.begin(), mount.end()));
    ev.constraints.push_back(*std::max_element(cone.begin(), cone.end()));
  } else {
    ev.constraints.insert(ev.constraints.end(), mount.begin(), mount.end());
    ev.constraints.insert(ev.constraints.end(), cone.begin(), cone.end());
  }
  ev.min_origin_distance = kInf;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double d = (sensor[i].origin - sensor[j].origin).norm();
      ev.min_origin_distance = std::min(ev.min_origin_distance, d);
      if (p.min_origin_separation > 0)
        ev.constraints.push_back((p.min_origin_separation - d) / p.mount_radius);
    }
  ev.max_violation = 0.0;
  for (const double c : ev.constraints) ev.max_violation = std::max(ev.max_violation, c);
  ev.feasible = ev.max_violation <= kLayoutFeasibilityTolerance;

  auto wanted = [&](LayoutObjective o) { return all_terms || weights_[int(o)] > 0; };
  // Far from feasible (a spot 100 px outside the image, or not formed), the expensive terms are
  // not computed during a search: they take their caps (the constraints dominate there anyway).
  const bool skip_expensive = !all_terms && ev.max_violation > kSkipExpensiveViolation;
  const double Zs = s.task.desired_depth;

  // L* and the noise propagation at the desired plane (nominal model, s* from the model).
  if (wanted(LayoutObjective::kConditioning) || wanted(LayoutObjective::kDecoupling) ||
      wanted(LayoutObjective::kNoise)) {
    try {
      const Surface<double> desired(plane_normal_form(PlaneDepth<double>{0.0, 0.0, Zs}));
      const LaserMeasurement<double> m = measure_spots(sensor, camera_, camera_, desired);
      for (const auto& spot : m.spots)
        if (spot.status != SpotStatus::kVisible && spot.status != SpotStatus::kOutsideImage)
          throw LayoutError("a spot is not formed at the desired pose");
      LaserFeatureSet set = make_features(p.features, sensor, s);
      set_feature_reference(set, m.measured);
      const MatX6<double> L = model_interaction<double>(set, sensor, m.measured);
      const bool plane_dof = s.controller.dof == ControlledDof::kPlane;
      const Eigen::MatrixXd Lc = plane_dof ? restrict_to_plane_dof<double>(L) : Eigen::MatrixXd(L);
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(Lc, Eigen::ComputeThinU | Eigen::ComputeThinV);
      const Eigen::VectorXd sv = svd.singularValues();
      ev.singular_values.assign(sv.data(), sv.data() + sv.size());
      const int r = std::min<int>(3, int(sv.size()));
      ev.conditioning = sv(0) > 0 ? sv(r - 1) / sv(0) : 0.0;
      ev.terms[int(LayoutObjective::kConditioning)] = 1.0 - ev.conditioning;

      Eigen::VectorXd norms = Lc.colwise().norm().transpose();
      if (norms.minCoeff() > 0) {
        const Eigen::MatrixXd Ln = Lc * norms.cwiseInverse().asDiagonal();
        const Eigen::MatrixXd C = Ln.transpose() * Ln;
        const double total = C.squaredNorm();
        const double diag = C.diagonal().squaredNorm();
        ev.terms[int(LayoutObjective::kDecoupling)] = (total - diag) / total;
      } else {
        ev.terms[int(LayoutObjective::kDecoupling)] = 1.0;
      }

      // Sigma_s = J_s blockdiag(sigma^2 A_k A_k') J_s', A_k = d x / d pixel.
      const Eigen::MatrixXd Js = feature_jacobian<double>(set, m.measured);
      Eigen::MatrixXd Sx = Eigen::MatrixXd::Zero(2 * n, 2 * n);
      for (int k = 0; k < n; ++k) {
        const Eigen::Matrix2d A = camera_.pixel_jacobian(m.measured[k]).inverse();
        Sx.block<2, 2>(2 * k, 2 * k) = p.noise_px * p.noise_px * A * A.transpose();
      }
      const Eigen::MatrixXd Ss = Js * Sx * Js.transpose();
      Eigen::VectorXd inv = Eigen::VectorXd::Zero(sv.size());
      for (int i = 0; i < sv.size(); ++i)
        if (sv(i) > 1e-12 * sv(0)) inv(i) = 1.0 / sv(i);
      const Eigen::MatrixXd Lplus = svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
      const Eigen::Matrix<double, 3, 6> Labg =
          plane_depth_interaction(PlaneDepth<double>{0, 0, Zs});
      const Eigen::MatrixXd P =
          plane_dof ? restrict_to_plane_dof<double>(MatX6<double>(Labg)) : Eigen::MatrixXd(Labg);
      const Eigen::MatrixXd Cp = P * Lplus * Ss * Lplus.transpose() * P.transpose();
      ev.noise_tilt_std_deg = std::sqrt(Cp(0, 0) + Cp(1, 1)) / kDegToRad;
      ev.noise_depth_std_mm = 1000.0 * std::sqrt(Cp(2, 2));
      ev.terms[int(LayoutObjective::kNoise)] =
          1000.0 * std::sqrt(Cp(0, 0) + Cp(1, 1) + Cp(2, 2) / (Zs * Zs));
    } catch (const std::exception&) {
      // Terms stay NaN: capped below.
    }
  }

  // Worst final tilt over the error box, s* from the model.
  if (wanted(LayoutObjective::kWorstTilt) && skip_expensive) {
    ev.worst_tilt_sample = "not computed (far from feasible)";
    ev.terms[int(LayoutObjective::kWorstTilt)] = kTermCap[int(LayoutObjective::kWorstTilt)];
  } else if (wanted(LayoutObjective::kWorstTilt)) {
    Scenario base = with_sensor(base_, sensor, p.features);
    base.task.desired = DesiredSource::kModel;
    const std::vector<BoxAxis> axes = box_axes(p);
    std::vector<TiltSample> plus, minus;
    double worst = 0.0;
    std::string worst_name = "none";
    bool failed = false;
    auto consider = [&](const TiltSample& t, const std::string& name) {
      ++ev.tilt_samples;
      if (!t.ok) {
        ++ev.tilt_failures;
        if (!failed) worst_name = name + " (no equilibrium)";
        failed = true;
        return;
      }
      if (!failed && t.tilt_deg > worst) worst = t.tilt_deg, worst_name = name;
    };
    for (const BoxAxis& axis : axes) {
      for (const double sign : {1.0, -1.0}) {
        Scenario sc = base;
        axis.apply(sc.errors, sign);
        const TiltSample t = equilibrium_tilt(sc);
        (sign > 0 ? plus : minus).push_back(t);
        consider(t, axis.name + (sign > 0 ? "+" : "-"));
      }
    }
    if (axes.empty()) consider(equilibrium_tilt(base), "centre");
    // The corner the linear model from the axis samples predicts worst.
    if (!axes.empty() && !failed) {
      const int m = int(axes.size());
      Eigen::Vector2d g0 = Eigen::Vector2d::Zero();
      std::vector<Eigen::Vector2d> g(m);
      for (int i = 0; i < m; ++i) {
        g0 += (plus[i].w + minus[i].w) / (2.0 * m);
        g[i] = (plus[i].w - minus[i].w) / 2.0;
      }
      double best = -1.0;
      unsigned best_mask = 0;
      for (unsigned mask = 0; mask < (1u << m); ++mask) {
        Eigen::Vector2d w = g0;
        for (int i = 0; i < m; ++i) w += ((mask >> i) & 1u ? 1.0 : -1.0) * g[i];
        if (w.norm() > best) best = w.norm(), best_mask = mask;
      }
      auto corner = [&](unsigned mask) {
        Scenario sc = base;
        for (int i = 0; i < m; ++i) axes[i].apply(sc.errors, (mask >> i) & 1u ? 1.0 : -1.0);
        return equilibrium_tilt(sc);
      };
      TiltSample current = corner(best_mask);
      consider(current, "predicted corner");
      // Products of errors (e.g. the focal scale with a principal-point offset: the focal error
      // alone gives no tilt) escape the linear model: climb over the box's vertices, flipping one
      // sign at a time, for at most two rounds.
      for (int round = 0; round < 2 && current.ok; ++round) {
        unsigned next_mask = best_mask;
        TiltSample next = current;
        for (int i = 0; i < m; ++i) {
          const unsigned mask = best_mask ^ (1u << i);
          const TiltSample t = corner(mask);
          consider(t, "corner after flipping " + axes[i].name);
          if (t.ok && t.tilt_deg > next.tilt_deg) next = t, next_mask = mask;
        }
        if (next_mask == best_mask) break;
        best_mask = next_mask;
        current = next;
      }
    }
    ev.worst_tilt_deg = failed ? kTermCap[int(LayoutObjective::kWorstTilt)] : worst;
    ev.worst_tilt_sample = worst_name;
    ev.terms[int(LayoutObjective::kWorstTilt)] = ev.worst_tilt_deg;
  }

  // Convergence from the initial poses (planar plant): the pose error left after the horizon T,
  // relative to the initial one.
  if (wanted(LayoutObjective::kConvergence) && skip_expensive) {
    ev.terms[int(LayoutObjective::kConvergence)] = kTermCap[int(LayoutObjective::kConvergence)];
  } else if (wanted(LayoutObjective::kConvergence)) {
    Scenario sc = with_sensor(base_, sensor, p.features);
    ev.convergence_horizon =
        std::min(s.simulation.t_final, p.convergence_time_constants / s.controller.gain);
    sc.simulation.t_final = ev.convergence_horizon;
    sc.simulation.period = std::min(sc.simulation.period, sc.simulation.t_final);
    std::optional<ServoSystem> sys;
    try {
      sys = build_servo_system(sc);
    } catch (const std::exception&) {
    }
    double total = 0.0, tilt_sum = 0.0, depth_sum = 0.0;
    const Eigen::Vector3d target = desired_pose_.p + Zs * desired_pose_.R.col(2);
    const double tilt0 = std::max(p.convergence_tilt_deg, 1.0);
    for (const double Z : {p.min_depth, p.max_depth})
      for (int a = 0; a < p.convergence_azimuths; ++a) {
        ++ev.convergence_runs;
        double cost = 2.0;
        if (sys) {
          const double az = 2 * kPi * a / p.convergence_azimuths;
          Pose<double> pose;
          pose.R =
              desired_pose_.R * so3_exp<double>(Eigen::Vector3d(std::cos(az), std::sin(az), 0.0) *
                                                (p.convergence_tilt_deg * kDegToRad));
          pose.p = target - Z * pose.R.col(2);
          try {
            SimulationOptions o;
            o.plant = PlantKind::kPlanar;
            o.record_samples = false;
            const SimulationSummary r = simulate(*sys, o, pose).summary;
            const double depth_error = std::abs(r.final_depth - Zs);
            if ((r.converged || r.reason == StopReason::kTimeLimit) &&
                std::isfinite(r.final_tilt_deg) && std::isfinite(depth_error)) {
              cost = 0.5 * (std::abs(r.final_tilt_deg) / tilt0 +
                            depth_error / std::max(std::abs(Z - Zs), 0.01));
              cost = std::min(cost, 2.0);
              ++ev.converged_runs;
              tilt_sum += std::abs(r.final_tilt_deg);
              depth_sum += 1000.0 * depth_error;
            }
          } catch (const std::exception&) {
          }
        }
        total += cost;
      }
    ev.mean_residual_tilt_deg = ev.converged_runs > 0 ? tilt_sum / ev.converged_runs : kNaN;
    ev.mean_residual_depth_mm = ev.converged_runs > 0 ? depth_sum / ev.converged_runs : kNaN;
    ev.terms[int(LayoutObjective::kConvergence)] = total / ev.convergence_runs;
  }

  ev.objective = 0.0;
  for (int i = 0; i < kLayoutObjectiveCount; ++i) {
    if (!wanted(LayoutObjective(i))) continue;
    if (!std::isfinite(ev.terms[i]) || ev.terms[i] > kTermCap[i]) ev.terms[i] = kTermCap[i];
    ev.objective += weights_[i] * ev.terms[i];
  }
  return ev;
}

}  // namespace slvs::inline analysis
