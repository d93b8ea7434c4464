#include <slvs/servo/servo_system.hpp>

#include <slvs/servo/closed_loop.hpp>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

namespace slvs::inline servo {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::Matrix3d rotation_deg(const Eigen::Vector3d& r) {
  return so3_exp<double>(r * kDegToRad);
}

bool needs_cross(FeatureSetKind k) {
  return k == FeatureSetKind::kPointsCombination || k == FeatureSetKind::kAreaAngles ||
         k == FeatureSetKind::kDecoupled || k == FeatureSetKind::kRobust;
}

LaserFeatureSet feature_set_from(const Scenario& s, const LaserSensor<double>& model_sensor) {
  switch (s.task.features) {
    case FeatureSetKind::kPlane3d:
      return Plane3dFeatures{model_sensor};
    case FeatureSetKind::kPoints:
      return s.task.point_coordinates == PointCoordinates::kEpipolar
                 ? PointFeatures::epipolar(model_sensor)
                 : PointFeatures::xy();
    case FeatureSetKind::kPointsCombination:
      return PointsCombinationFeatures{};
    case FeatureSetKind::kAreaAngles:
      return AreaAnglesFeatures{};
    case FeatureSetKind::kDecoupled:
      return DecoupledFeatures{s.sensor.half_width};
    case FeatureSetKind::kRobust:
      return RobustFeatures{};
    case FeatureSetKind::kObjectPoints:
      break;
  }
  throw ServoError("task.features: not a laser feature set");
}

// Default desired pose of a laser task: facing the surface along its normal at desired_depth,
// at the point where the initial optical axis meets it, keeping the initial x axis as far as
// possible.
Pose<double> default_desired_pose(const ServoSystem& sys) {
  const TaskConfig& task = sys.scenario.task;
  const Pose<double> start =
      pose_from_position_rotation_deg<double>(task.initial_position, task.initial_rotation_deg);
  const Eigen::Vector3d z0 = start.R.col(2);
  const RayHit<double> hit = intersect(sys.surface_world, start.p, z0);
  if (hit.status != RayHitStatus::kHit)
    throw ServoError(
        "task: the initial optical axis does not meet the surface; give task.desired_position "
        "and task.desired_rotation_deg");
  const Eigen::Vector3d P = start.p + hit.mu * z0;
  Eigen::Vector3d n = unit_normal(sys.surface_world, P);
  if (n.dot(start.p - P) < 0) n = -n;  // towards the camera
  const Eigen::Vector3d z = -n;
  Eigen::Vector3d x = start.R.col(0) - z * z.dot(start.R.col(0));
  if (x.norm() < 1e-9) x = start.R.col(1).cross(z);
  x.normalize();
  Pose<double> desired;
  desired.R.col(0) = x;
  desired.R.col(1) = z.cross(x);
  desired.R.col(2) = z;
  desired.p = P + n * task.desired_depth;
  return desired;
}

int numerical_rank(const Eigen::MatrixXd& M) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
  const auto& sv = svd.singularValues();
  int r = 0;
  for (int i = 0; i < sv.size(); ++i)
    if (sv(i) > 1e-9 * sv(0)) ++r;
  return r;
}

std::string lost_reason(int index, SpotStatus status, const char* what) {
  return std::string(what) + " " + std::to_string(index + 1) + " " + to_string(status);
}

// Object point k in the camera frame, its image and status through `camera`.
struct ObjectView {
  std::vector<Eigen::Vector3d> P;
  std::vector<Eigen::Vector2d> x, pixels;
  std::vector<SpotStatus> statuses;
  double margin = std::numeric_limits<double>::infinity();
  int margin_index = -1;
  int first_lost = -1;
};

ObjectView view_object(const std::vector<Eigen::Vector3d>& world_points, const Pose<double>& pose,
                       const PinholeCamera<double>& camera) {
  ObjectView v;
  const Pose<double> inv = pose.inverse();
  for (std::size_t k = 0; k < world_points.size(); ++k) {
    const Eigen::Vector3d P = inv.transform(world_points[k]);
    Eigen::Vector2d x = Eigen::Vector2d::Zero(), px = Eigen::Vector2d::Zero();
    SpotStatus st = SpotStatus::kBehindCamera;
    if (P.z() > 0) {
      x = P.head<2>() / P.z();
      px = camera.pixel(x);
      st = camera.in_image(px) ? SpotStatus::kVisible : SpotStatus::kOutsideImage;
    }
    const double mk =
        P.z() > 0 ? std::min(camera.border_margin(px), 1000.0 * P.z()) : 1000.0 * P.z();
    if (mk < v.margin) v.margin = mk, v.margin_index = int(k);
    if (st != SpotStatus::kVisible && v.first_lost < 0) v.first_lost = int(k);
    v.P.push_back(P), v.x.push_back(x), v.pixels.push_back(px), v.statuses.push_back(st);
  }
  return v;
}

// Control law (closed_loop.hpp) and the conditioning of the used L_hat on the controlled DOF.
void close_loop(const ServoSystem& sys, const MatX6<double>& L_current, Evaluation& ev) {
  const ControlOutput<double> u = control_output<double>(sys, ev.s, L_current);
  ev.e = u.e;
  ev.L_hat = u.L_hat;
  ev.gain = u.gain;
  ev.v_command = u.v_command;
  ev.v_applied = u.v_applied;
  const Eigen::MatrixXd Lc =
      sys.plane_dof_only ? restrict_to_plane_dof<double>(ev.L_hat) : Eigen::MatrixXd(ev.L_hat);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Lc);
  const auto& sv = svd.singularValues();
  const int r = std::max(1, std::min<int>(sys.L_star_rank, sv.size()));
  ev.lhat_conditioning = sv(0) > 0 ? sv(r - 1) / sv(0) : 0.0;
}

// Truth at a configuration: spots, pixels, statuses, validity margin, axis tilt and depth, and
// (when every spot is visible) the true L of the features measured from those pixels.
Evaluation laser_truth(const ServoSystem& sys, const Surface<double>& surface_c,
                       LaserMeasurement<double>& m, ImageBorder border = ImageBorder::kHard) {
  Evaluation ev;
  m = measure_spots(sys.true_sensor, sys.true_camera, sys.model_camera, surface_c);
  ev.validity_margin = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < m.spots.size(); ++k) {
    const Spot<double>& sp = m.spots[k];
    ev.pixels.push_back(sp.pixel);
    ev.statuses.push_back(sp.status);
    if (sp.status == SpotStatus::kVisible || sp.status == SpotStatus::kOutsideImage ||
        sp.status == SpotStatus::kBehindCamera) {
      const double incidence = std::abs(sp.normal.dot(sys.true_sensor[k].direction));
      double mk = std::min(1000.0 * sp.P.z(), 1000.0 * (incidence - kGrazingIncidence));
      if (sp.status != SpotStatus::kBehindCamera)
        mk = std::min(mk, sys.true_camera.border_margin(sp.pixel));
      if (mk < ev.validity_margin) ev.validity_margin = mk, ev.margin_index = int(k);
    } else if (ev.validity_margin > -1.0) {
      ev.validity_margin = -1.0, ev.margin_index = int(k);
    }
  }
  axis_tilt_and_depth(surface_c, ev.tilt_deg, ev.depth);
  if (!m.all_visible) {
    ev.invalid_reason = lost_reason(m.first_lost, m.spots[m.first_lost].status, "spot");
    ev.validity_margin = std::min(ev.validity_margin, 0.0);
    const bool only_outside_image =
        std::all_of(m.spots.begin(), m.spots.end(), [](const Spot<double>& sp) {
          return sp.status == SpotStatus::kVisible || sp.status == SpotStatus::kOutsideImage;
        });
    if (border == ImageBorder::kHard || !only_outside_image) return ev;
  }
  ev.valid = true;
  ev.L = true_interaction(sys.features, sys.true_sensor, sys.true_camera, sys.model_camera, m);
  return ev;
}

void control_from_measured(const ServoSystem& sys, const ImagePoints<double>& measured,
                           Evaluation& ev) {
  ev.s = feature_value<double>(sys.features, measured);
  const bool current_needed = sys.scenario.controller.interaction != InteractionChoice::kDesired;
  close_loop(sys,
             current_needed ? model_interaction<double>(sys.features, sys.model_sensor, measured)
                            : sys.L_star,
             ev);
}

Evaluation evaluate_laser(const ServoSystem& sys, const Surface<double>& surface_c,
                          ImageBorder border) {
  LaserMeasurement<double> m;
  Evaluation ev = laser_truth(sys, surface_c, m, border);
  if (ev.valid) control_from_measured(sys, m.measured, ev);
  return ev;
}

MatX6<double> object_interaction(const std::vector<Eigen::Vector2d>& x,
                                 const std::vector<double>& Z) {
  std::vector<Mat26<double>> Lx;
  for (std::size_t k = 0; k < x.size(); ++k)
    Lx.push_back(object_point_interaction<double>(x[k], Z[k]));
  return stacked_point_interaction(Lx);
}

}  // namespace

PinholeCamera<double> camera_from(const CameraConfig& c) {
  PinholeCamera<double> cam;
  cam.fx = c.fx, cam.fy = c.fy, cam.u0 = c.u0, cam.v0 = c.v0, cam.k1 = c.k1, cam.k2 = c.k2;
  cam.width = c.width, cam.height = c.height;
  return cam;
}

LaserSensor<double> nominal_sensor_from(const SensorConfig& c) {
  if (c.layout == SensorLayout::kCross) return nominal_cross(c.half_width);
  LaserSensor<double> sensor;
  for (const auto& l : c.lasers) sensor.push_back({l.origin, l.direction.normalized()});
  return sensor;
}

PinholeCamera<double> true_camera_from(const CameraConfig& c, const ErrorsConfig& err) {
  PinholeCamera<double> cam = camera_from(c);
  cam.fx *= err.fx_scale;
  cam.fy *= err.fy_scale;
  cam.u0 += err.u0_offset;
  cam.v0 += err.v0_offset;
  return cam;
}

Surface<double> surface_from(const SurfaceConfig& c) {
  switch (c.type) {
    case SurfaceType::kPlane:
      return plane_through<double>(c.point, c.normal);
    case SurfaceType::kSphere:
      return sphere<double>(c.center, c.radius);
    case SurfaceType::kEllipticCylinder:
      return elliptic_cylinder<double>(c.center, c.axis, c.major_direction, c.radii(0), c.radii(1));
    case SurfaceType::kHyperbolicCylinder:
      return hyperbolic_cylinder<double>(c.center, c.axis, c.major_direction, c.radii(0),
                                         c.radii(1));
    case SurfaceType::kQuadric:
      return Quadric<double>{c.Q, c.q, c.q0};
  }
  throw ServoError("surface.type: unsupported");
}

void axis_tilt_and_depth(const Surface<double>& surface_c, double& tilt_deg, double& depth) {
  const RayHit<double> hit =
      intersect<double>(surface_c, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  if (hit.status != RayHitStatus::kHit) {
    tilt_deg = depth = kNaN;
    return;
  }
  depth = hit.mu;
  const Eigen::Vector3d n = unit_normal(surface_c, Eigen::Vector3d(0, 0, hit.mu));
  tilt_deg = std::atan2(n.head<2>().norm(), std::abs(n.z())) / kDegToRad;  // exact near 0
}

Evaluation evaluate_from_pixels(const ServoSystem& sys, const std::vector<Eigen::Vector2d>& pixels,
                                const Surface<double>& surface_c) {
  if (sys.object_task) throw ServoError("task.features: evaluate_from_pixels needs laser features");
  if (pixels.size() != sys.model_sensor.size())
    throw ServoError("evaluate_from_pixels: one pixel per laser is needed");
  LaserMeasurement<double> m;
  Evaluation ev = laser_truth(sys, surface_c, m);
  if (!ev.valid) return ev;
  ImagePoints<double> measured;
  for (const auto& px : pixels) measured.push_back(sys.model_camera.normalised(px));
  ev.pixels = pixels;
  control_from_measured(sys, measured, ev);
  return ev;
}

PlaneDepth<double> plane_in_camera(const ServoSystem& sys, const Pose<double>& pose) {
  const auto* plane = std::get_if<Plane<double>>(&sys.surface_world);
  if (!plane) throw ServoError("surface.type: the reduced planar model needs a plane");
  return plane_depth_form(plane->pulled_back(pose));
}

Evaluation evaluate_plane(const ServoSystem& sys, const PlaneDepth<double>& plane,
                          ImageBorder border) {
  if (sys.object_task)
    throw ServoError("task.features: the reduced planar model needs laser features");
  if (!sys.surface_is_plane)
    throw ServoError("surface.type: the reduced planar model needs a plane");
  return evaluate_laser(sys, Surface<double>(plane_normal_form(plane)), border);
}

Evaluation evaluate_pose(const ServoSystem& sys, const Pose<double>& pose, ImageBorder border) {
  if (!sys.object_task) return evaluate_laser(sys, pulled_back(sys.surface_world, pose), border);
  Evaluation ev;
  const ObjectView view = view_object(sys.object_points_world, pose, sys.true_camera);
  ev.pixels = view.pixels;
  ev.statuses = view.statuses;
  ev.validity_margin = view.margin;
  ev.margin_index = view.margin_index;
  axis_tilt_and_depth(pulled_back(sys.surface_world, pose), ev.tilt_deg, ev.depth);
  if (view.first_lost >= 0) {
    ev.invalid_reason = lost_reason(view.first_lost, view.statuses[view.first_lost], "point");
    ev.validity_margin = std::min(ev.validity_margin, 0.0);
    return ev;
  }
  ev.valid = true;
  const std::size_t n = view.x.size();
  std::vector<Eigen::Vector2d> measured;
  std::vector<double> Z_true, Z_hat;
  std::vector<Mat26<double>> Lx;
  std::vector<Mat2<double>> J;
  for (std::size_t k = 0; k < n; ++k) {
    measured.push_back(sys.model_camera.normalised(view.pixels[k]));
    Z_true.push_back(view.P[k].z());
    Lx.push_back(object_point_interaction<double>(view.x[k], view.P[k].z()));
    J.push_back(measurement_jacobian(sys.true_camera, sys.model_camera, view.x[k], measured[k]));
  }
  ev.s.resize(2 * n);
  for (std::size_t k = 0; k < n; ++k) ev.s.segment<2>(2 * k) = measured[k];
  ev.L = stacked_point_interaction(Lx, &J);
  switch (sys.scenario.task.depth) {
    case DepthChoice::kTrue:
      Z_hat = Z_true;
      break;
    case DepthChoice::kDesired:
      Z_hat = sys.desired_depths;
      break;
    case DepthChoice::kConstant:
      Z_hat.assign(n, sys.scenario.task.depth_value);
      break;
  }
  close_loop(sys, object_interaction(measured, Z_hat), ev);
  return ev;
}

ServoSystem build_servo_system(const Scenario& scenario) {
  ServoSystem sys;
  sys.scenario = scenario;
  const TaskConfig& task = scenario.task;
  const ErrorsConfig& err = scenario.errors;
  sys.object_task = task.features == FeatureSetKind::kObjectPoints;
  sys.plane_dof_only = scenario.controller.dof == ControlledDof::kPlane;

  // Belief.
  sys.model_camera = camera_from(scenario.camera);
  sys.model_sensor = nominal_sensor_from(scenario.sensor);
  if (needs_cross(task.features) && scenario.sensor.layout != SensorLayout::kCross)
    throw ServoError(std::string("task.features: ") + to_string(task.features) +
                     " needs sensor.layout = \"cross\"");
  if (sys.model_sensor.size() < 3 && !sys.object_task)
    throw ServoError("sensor.laser: at least 3 lasers are needed");

  // Truth.
  sys.true_camera = true_camera_from(scenario.camera, err);
  sys.true_sensor = moved_sensor<double>(sys.model_sensor, rotation_deg(err.sensor_rotation_deg),
                                         err.sensor_translation);
  if (!err.lasers.empty()) {
    if (err.lasers.size() != sys.true_sensor.size())
      throw ServoError("errors.laser: needs one entry per laser (" +
                       std::to_string(sys.true_sensor.size()) + ")");
    for (std::size_t k = 0; k < err.lasers.size(); ++k)
      sys.true_sensor[k] = perturbed_laser<double>(
          sys.true_sensor[k], rotation_deg(err.lasers[k].rotation_deg), err.lasers[k].translation);
  }
  sys.surface_world = surface_from(scenario.surface);
  sys.surface_is_plane = std::holds_alternative<Plane<double>>(sys.surface_world);
  sys.hand_eye = rotation_deg(err.hand_eye_rotation_deg);

  // Desired pose.
  if (task.desired_position.has_value() != task.desired_rotation_deg.has_value())
    throw ServoError("task.desired_position: give both desired_position and desired_rotation_deg");
  if (task.desired_position)
    sys.desired_pose =
        pose_from_position_rotation_deg<double>(*task.desired_position, *task.desired_rotation_deg);
  else if (sys.object_task)
    throw ServoError("task.desired_position: object_points needs the desired pose");
  else
    sys.desired_pose = default_desired_pose(sys);

  const bool taught = task.desired == DesiredSource::kTaught;
  if (sys.object_task) {
    if (task.points.size() < 3)
      throw ServoError("task.point: object_points needs at least 3 points");
    sys.object_points_world = task.points;
    // The controller knows the object model: depths at the desired pose.
    const ObjectView model_view = view_object(task.points, sys.desired_pose, sys.model_camera);
    for (const auto& P : model_view.P) sys.desired_depths.push_back(P.z());
    const ObjectView view =
        taught ? view_object(task.points, sys.desired_pose, sys.true_camera) : model_view;
    if (view.first_lost >= 0)
      throw ServoError("desired pose: " +
                       lost_reason(view.first_lost, view.statuses[view.first_lost], "point"));
    for (std::size_t k = 0; k < view.x.size(); ++k)
      sys.desired_points.push_back(taught ? sys.model_camera.normalised(view.pixels[k])
                                          : view.x[k]);
    sys.s_star.resize(2 * view.x.size());
    for (std::size_t k = 0; k < view.x.size(); ++k)
      sys.s_star.segment<2>(2 * k) = sys.desired_points[k];
    sys.L_star = object_interaction(sys.desired_points, sys.desired_depths);
    sys.feature_names = PointFeatures::xy().component_names(view.x.size());  // x1 y1 x2 ...
  } else {
    try {
      sys.features = feature_set_from(scenario, sys.model_sensor);
    } catch (const std::invalid_argument& e) {
      throw ServoError(std::string("task.features: ") + e.what());
    }
    LaserMeasurement<double> m;
    if (taught) {
      m = measure_spots(sys.true_sensor, sys.true_camera, sys.model_camera,
                        pulled_back(sys.surface_world, sys.desired_pose));
    } else {
      const Surface<double> model_plane =
          plane_normal_form(PlaneDepth<double>{0.0, 0.0, task.desired_depth});
      m = measure_spots(sys.model_sensor, sys.model_camera, sys.model_camera, model_plane);
    }
    if (!m.all_visible)
      throw ServoError(std::string("desired pose: ") +
                       lost_reason(m.first_lost, m.spots[m.first_lost].status, "spot"));
    sys.desired_points = m.measured;
    set_feature_reference(sys.features, sys.desired_points);
    sys.s_star = feature_value<double>(sys.features, sys.desired_points);
    sys.L_star = model_interaction<double>(sys.features, sys.model_sensor, sys.desired_points);
    sys.feature_names = feature_component_names(sys.features, sys.model_sensor.size());
  }
  if (!sys.s_star.allFinite() || !sys.L_star.allFinite())
    throw ServoError("desired pose: the desired features or L* are not finite");
  sys.L_star_rank = numerical_rank(sys.plane_dof_only ? restrict_to_plane_dof<double>(sys.L_star)
                                                      : Eigen::MatrixXd(sys.L_star));
  const int wanted = sys.plane_dof_only ? 3 : std::min<int>(6, sys.L_star.rows());
  if (sys.L_star_rank < std::min(wanted, 3))
    throw ServoError("controller: L* is singular on the controlled DOF (rank " +
                     std::to_string(sys.L_star_rank) + ")");

  // The start must be valid.
  const Pose<double> start =
      pose_from_position_rotation_deg<double>(task.initial_position, task.initial_rotation_deg);
  const Evaluation ev = evaluate_pose(sys, start);
  if (!ev.valid)
    throw ServoError("task.initial_position: at the initial pose, " + ev.invalid_reason);
  if (!ev.v_applied.allFinite())
    throw ServoError("task.initial_position: non-finite control at the initial pose");
  return sys;
}

Pose<double> pose_for_plane(const ServoSystem& sys, const Eigen::Vector3d& x) {
  const auto* plane = std::get_if<Plane<double>>(&sys.surface_world);
  if (!plane) throw ServoError("surface.type: a pose from a plane needs a planar surface");
  const Pose<double>& Pd = sys.desired_pose;
  const Eigen::Vector3d nw = plane->n.normalized();
  const double dw = plane->d / plane->n.norm();
  const Eigen::Vector3d nd = Pd.R.transpose() * nw;  // the desired normal in the camera frame
  const double dd = nw.dot(Pd.p) + dw;
  // Z = a X + b Y + g  <=>  (a, b, -1).P + g = 0, with the sign of the desired normal.
  Eigen::Vector3d n(x(0), x(1), -1.0);
  double d = x(2);
  const double s = n.norm();
  n /= s, d /= s;
  if (n.dot(nd) < 0) n = -n, d = -d;
  const Eigen::Matrix3d Q = Eigen::Quaterniond::FromTwoVectors(n, nd).toRotationMatrix();
  Pose<double> pose = Pd;
  pose.R = Pd.R * Q;
  pose.p = Pd.p + (d - dd) * nw;
  const PlaneDepth<double> back = plane_in_camera(sys, pose);
  if (!(std::abs(back.alpha - x(0)) < 1e-9 && std::abs(back.beta - x(1)) < 1e-9 &&
        std::abs(back.gamma - x(2)) < 1e-9 * std::max(1.0, std::abs(x(2)))))
    throw ServoError("pose_for_plane: the plane is not reproduced");
  return pose;
}

}  // namespace slvs::inline servo
