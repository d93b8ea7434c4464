// The systems the independent checker re-verifies (internal to check_certificate): each built
// from the certificate alone, with the checker's own rules of what it covers.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <slvs/checker/check_common.hpp>
#include <slvs/scenario/scenario.hpp>

namespace slvs::inline checker::detail {

// "servo_planar": the reduced continuous planar loop of the certificate's scenario_toml, with the
// parameters of "parameters" (errors.fx_scale, errors.fy_scale, errors.u0_offset,
// errors.v0_offset, controller.gain). The loop represents: the pinhole camera without distortion,
// any laser sensor and its errors, a planar surface, the laser feature sets, taught s*, the
// desired pose, a constant gain, the interaction choices, the controlled DOF and the hand-eye
// rotation. The claim is about the ODE from every start of the set, so the keys of the
// simulation's integration and stopping (t_final, rtol, atol, tolerance, max_steps, period in
// continuous mode), the initial pose and controller.singular_threshold do not enter it. Every
// other departure is refused (servo_refusals); then the function returns nullptr with the
// reasons in `refusals`. Malformed fields throw (bad).
std::unique_ptr<CheckedSystem> make_servo_system(const json& certificate,
                                                 const CheckOptions& options, CBox& parameter_box,
                                                 std::vector<std::string>& refusals);
// What the proof does not cover in this scenario and parameter list, one line each.
std::vector<std::string> servo_refusals(const Scenario& scenario,
                                        const std::vector<std::string>& parameter_keys);

// "polynomial": dx/dt = f(x), each component a sum of terms coefficient * prod x_j^e_j
// (system.field, the form of certify_polynomial.hpp), no parameters and no validity condition.
// The equilibrium is V's centre, proved exactly: f(x*) evaluated in MPFI is the point 0.
// The oracle is the same polynomial evaluated in long double by Horner-free direct sums (its
// error bound is stated in the sample's tolerance).
std::unique_ptr<CheckedSystem> make_polynomial_system(const json& certificate, CBox& parameter_box);

}  // namespace slvs::inline checker::detail
