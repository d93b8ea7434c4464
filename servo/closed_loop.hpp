// The controller of a servo system and the reduced planar closed loop, templated over the scalar
// (double, autodiff for Jacobians, intervals for proofs).
//
//   e = s - s*;  L_hat = current | L* | (current + L*)/2;  lambda = gain(|e|) (adaptive or fixed);
//   v = -lambda L_hat^+ e on the controlled DOF, scaled down to the speed limits;
//   applied screw = (R_he V, R_he W)  (hand-eye rotation error).
// Planar closed loop, laser tasks on a plane: the state x = (alpha, beta, gamma) is the true plane
// Z = alpha X + beta Y + gamma in the camera frame, and dx/dt = L_abg(x) v_applied(x).
#pragma once

#include <cmath>

#include <slvs/servo/servo_system.hpp>

namespace slvs::inline servo {

template <class S>
struct ControlOutput {
  VecX<S> e;
  MatX6<S> L_hat;
  Vec6<S> v_command, v_applied;
  S gain;
};

// The control from measured features s, given the controller's current L_hat (only read when
// the interaction choice needs it).
template <class S>
ControlOutput<S> control_output(const ServoSystem& sys, const VecX<S>& s,
                                const MatX6<S>& L_current) {
  using std::exp;
  using std::sqrt;
  const ControllerConfig& c = sys.scenario.controller;
  ControlOutput<S> out;
  out.e = s - sys.s_star.cast<S>();
  const MatX6<S> L_star = sys.L_star.cast<S>();
  switch (c.interaction) {
    case InteractionChoice::kCurrent:
      out.L_hat = L_current;
      break;
    case InteractionChoice::kDesired:
      out.L_hat = L_star;
      break;
    case InteractionChoice::kMean:
      out.L_hat = S(0.5) * (L_current + L_star);
      break;
  }
  out.gain = gain_schedule(c).at<S>(out.e);
  Vec6<S> v = control_screw<S>(out.L_hat, out.e, sys.plane_dof_only, out.gain);
  S scale(1);
  const S vn = sqrt(v.template head<3>().squaredNorm()),
          wn = sqrt(v.template tail<3>().squaredNorm());
  if (c.max_linear_speed > 0 && vn * scale > S(c.max_linear_speed))
    scale = S(c.max_linear_speed) / vn;
  if (c.max_angular_speed > 0 && wn * scale > S(c.max_angular_speed))
    scale = S(c.max_angular_speed) / wn;
  out.v_command = v * scale;
  const Mat3<S> R = sys.hand_eye.cast<S>();
  out.v_applied.template head<3>() = R * out.v_command.template head<3>();
  out.v_applied.template tail<3>() = R * out.v_command.template tail<3>();
  return out;
}

// The controller's output from the measured normalised points of a laser task.
template <class S>
ControlOutput<S> laser_control(const ServoSystem& sys, const ImagePoints<S>& measured) {
  const VecX<S> s = feature_value<S>(sys.features, measured);
  const bool current_needed = sys.scenario.controller.interaction != InteractionChoice::kDesired;
  const MatX6<S> L_current = current_needed
                                 ? model_interaction<S>(sys.features, sys.model_sensor, measured)
                                 : MatX6<S>(sys.L_star.cast<S>());
  return control_output<S>(sys, s, L_current);
}

// dx/dt of the planar closed loop at x = (alpha, beta, gamma). Spots are cast by the true sensor
// on the plane and read through the true and model cameras; no visibility check is made here
// (callers check it on double values).
template <class S>
Vec3<S> planar_closed_loop_rate(const ServoSystem& sys, const Vec3<S>& x) {
  const PlaneDepth<S> plane{x(0), x(1), x(2)};
  const Surface<S> surface(plane_normal_form(plane));
  const LaserMeasurement<S> m =
      measure_spots(cast_sensor<double, S>(sys.true_sensor), sys.true_camera.cast<S>(),
                    sys.model_camera.cast<S>(), surface);
  const ControlOutput<S> u = laser_control<S>(sys, m.measured);
  return plane_depth_interaction(plane) * u.v_applied;
}

}  // namespace slvs::inline servo
