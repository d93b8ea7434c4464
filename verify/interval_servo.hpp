// Branch-free evaluation of the reduced planar closed loop over boxes of states and parameters,
// with outward rounding (docs/certify.md section 2).
//
// State x = (alpha, beta, gamma): the true plane Z = alpha X + beta Y + gamma in the camera frame.
// Parameters p: a chosen subset of the true intrinsics (errors.fx_scale, errors.fy_scale,
// errors.u0_offset, errors.v0_offset) and the gain (controller.gain); the other scenario values
// are constants.
//
// The loop, for laser k = (O, u) of the TRUE sensor (doubles from build_servo_system):
//   mu_k = (alpha O_x + beta O_y + gamma - O_z) / (u_z - alpha u_x - beta u_y),
//   P_k = O + mu_k u,  x_k = X_k / Z_k,  y_k = Y_k / Z_k;
//   true pixel  (u0 + du + fx sx x_k,  v0 + dv + fy sy y_k)   (no distortion);
//   measured    x~_k = sx x_k + du / fx,  y~_k = sy y_k + dv / fy  (read with the model camera);
//   s = s(x~) (the feature set), e = s - s*;  L_hat = L*, current, or their mean;
//   v = -lambda L_hat^+ e on the controlled DOF;  applied (R_he V, R_he W);  dx/dt = L_abg(x) v.
// With s* "taught", s* = s(x~(x_d; p)) is measured by the true camera at the desired plane x_d,
// and L* = L_hat there: both depend on p, and e(x_d; p) = 0 for every p, so x_d is an
// equilibrium for every p. With s* "model", s* and L* are the system's constants.
//
// Every branch of the generic model code (cast_spot, intersect, camera.normalised) is replaced
// by the formulas above; the feature values and Jacobians, the plane fit and the spot
// interaction matrices come from the templated model code, which is branch-free for these sets
// (area_angles is evaluated here: its atan has a rigorous enclosure, and |area| is the area with
// the sign it has at the desired pose, a validity condition). The pseudo-inverse is solved by
// Gaussian elimination preconditioned by the inverse of the midpoint matrix (normal equations
// when L_hat is not square), so no pivot choice depends on an interval comparison.
//
// Validity (every spot usable, as the simulator's events require): mu_k > 0, Z_k > 0,
// |n . u_k| > 1e-6 (n the unit plane normal), 0 < u < width and 0 < v < height for the true pixel,
// and area_angles' signed area keeps its desired sign. An interval evaluation is `valid` when
// every such margin is certainly positive over the box, and `defined` when no operation was
// undefined (a denominator or a pivot that may vanish).
//
// Refused (ServoError, one line naming the key): non-planar surfaces, object points, distortion
// (camera.k1, camera.k2 != 0), an adaptive gain, speed saturation, parameters other than the five
// above.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <slvs/model/enum_names.hpp>
#include <slvs/servo/servo_system.hpp>
#include <slvs/verify/interval.hpp>

namespace slvs::inline verify {

enum class ServoParameter { kFxScale, kFyScale, kU0Offset, kV0Offset, kGain };
constexpr auto names_of(ServoParameter) {
  return names_in_order<ServoParameter>({"errors.fx_scale", "errors.fy_scale", "errors.u0_offset",
                                         "errors.v0_offset", "controller.gain"});
}

// "errors.fx_scale" or "fx_scale", ..., "controller.gain" or "gain".
std::optional<ServoParameter> servo_parameter_from_key(std::string_view key);
// "errors.fx_scale", ...: the scenario key of a parameter.
inline const char* servo_parameter_key(ServoParameter parameter) {
  return to_string(parameter);
}

// Double evaluation (the same formulas), with optional Jacobians by forward-mode autodiff.
struct ServoPoint {
  bool defined = false;  // finite
  double margin = 0.0;   // > 0 iff valid (smallest normalised validity margin)
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  Eigen::VectorXd e;
  Eigen::MatrixXd jac_f;  // 3 x (3 + m): d f / d (x, p)
  Eigen::MatrixXd jac_e;  // n_e x (3 + m)
};

// What evaluate(box) computes besides f and e.
enum class BoxCandidate { kNone, kQuadratic, kError };

struct ServoBoxOptions {
  bool slope_at_desired = true;  // taught s*: also e in J_e(hull(X, x_d)) (X - x_d)
  bool jacobian = false;         // d f / dx and d e / dx over the box
  // V and dV/dt: quadratic V = (x - center)' P (x - center), or error V = |e|^2 (which needs
  // and implies the Jacobian).
  BoxCandidate candidate = BoxCandidate::kNone;
  Eigen::Matrix3d P = Eigen::Matrix3d::Identity();
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  // A margin counts as certainly positive when its lower bound exceeds this fraction of its
  // enclosure's width (room for an independent re-evaluation).
  double validity_safety = 0.0;
};

// Enclosures over a box of (x, p), from first-order Taylor models in (x, p)
// (interval_taylor.hpp).
struct ServoBox {
  bool defined = false;    // no undefined operation (possibly vanishing denominator or pivot)
  bool valid = false;      // every validity margin certainly > 0 over the box
  IntervalVector f;        // 3, encloses dx/dt over the box
  IntervalVector e;        // n_e, encloses e over the box
  IntervalMatrix jac_x;    // 3 x 3, d f / dx over the box (options.jacobian)
  IntervalMatrix jac_e_x;  // n_e x 3, d e / dx over the box (options.jacobian)
  Interval V, Vdot;        // the candidate's, when asked
  // For splitting, per dimension (3 + m): |first-order coefficient| of dV/dt (the width it
  // contributes), and of the validity margin furthest from being proved (0 when valid).
  Eigen::VectorXd vdot_hint, validity_hint;
  double vdot_remainder = 0.0;  // the Taylor model's remainder of dV/dt
};

// Enclosures of the parameter-only stage over a box of p (taught s*): s*(p), L*(p) and, with
// L* in the control law, G(p) = -lambda R_he L*(p)^+ (6 x n_e: v_applied = G e).
struct ServoStageBox {
  bool defined = false;  // no undefined operation (a pivot of the pseudo-inverse may vanish)
  IntervalVector s_star;
  IntervalMatrix L_star;  // n_e x 6
  IntervalMatrix G;       // 6 x n_e (empty unless interaction = desired)
};

class ServoIntervalModel {
 public:
  // Builds the servo system (build_servo_system) and checks what the interval evaluation
  // supports. The parameters are in the order of `parameters` (no repeats).
  ServoIntervalModel(const Scenario& scenario, std::vector<ServoParameter> parameters);
  ~ServoIntervalModel();
  ServoIntervalModel(const ServoIntervalModel&) = delete;
  ServoIntervalModel& operator=(const ServoIntervalModel&) = delete;

  const ServoSystem& system() const;
  const std::vector<ServoParameter>& parameters() const;
  int parameter_count() const;
  int feature_dimension() const;
  // s* taught: e(x_d; p) = 0 and dx/dt(x_d; p) = 0 for every p.
  bool taught() const;
  // The desired plane x_d in the camera frame (the desired pose's plane, as doubles).
  const Eigen::Vector3d& desired_plane() const;
  // The scenario's values of the parameters.
  Eigen::VectorXd nominal_parameters() const;
  // The scenario with the parameters set to p (re-validated).
  Scenario scenario_with(const Eigen::VectorXd& p) const;

  ServoPoint evaluate(const Eigen::Vector3d& x, const Eigen::VectorXd& p,
                      bool jacobians = false) const;
  // x: 3 intervals, p: m intervals.
  ServoBox evaluate(const IntervalVector& x, const IntervalVector& p,
                    const ServoBoxOptions& options = {}) const;

  // p: m intervals. From the models evaluate(x, p) uses (the same cache).
  ServoStageBox evaluate_stage(const IntervalVector& p) const;
  // Models of the parameter-only stage over a parameter box: order 2 (the default) takes the
  // value and derivatives at the box's midpoint and encloses the rest with second-order Taylor
  // models on `subdivisions`^m sub-boxes (default 2); order 1 is one first-order Taylor model
  // over the box. Clears the stage cache.
  void set_stage_order(int order, int subdivisions = 2);

  // Statistics of the stage cache (p-only work: s*, L*, the pseudo-inverse of L*).
  long cache_hits() const;
  long cache_misses() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Rigorous enclosure of atan over an interval (argument halving and the alternating Taylor
// series with its remainder bound, in interval arithmetic).
Interval rigorous_atan(const Interval& x);

}  // namespace slvs::inline verify
