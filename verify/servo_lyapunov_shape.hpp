// The planar servo loop's quadratic candidate chosen by semidefinite programming
// (lyapunov_sdp.hpp), for a parameter box (docs/certify.md section 3).
//
//   servo_sdp_P: the P of the largest common decay rate mu* of the sampled linearisations
//     A_k = df/dx (x_d; p_k) (max_common_decay): the robust P by a real SDP solver.
//   servo_shape_P: the P whose level set {d' P d <= 1}, d = x - x_d, is as large as possible
//     (log det) while V decays at rate mu = mu_fraction * mu* on every A_k, and no sampled
//     point where the loop fails lies inside it. The failures are found along `rays`
//     quasi-random directions u from x_d (in coordinates scaled by the search box), for the
//     box's centre and corners (at most 16) and 4 seeded random parameters: the first point
//     x_d + t u where the loop is invalid (a spot behind the camera, grazing or outside the
//     image: the binding constraint at the target box) and, after a first shape, where
//     dV/dt >= 0 for that P (two rounds). Each such point is an excluded point of the SDP.
// Both return only candidates: the certification proves (or not) what they give. Throws
// ServoError when the linearisations have no common Lyapunov function (no decay rate > 0).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include <slvs/verify/certify.hpp>
#include <slvs/verify/interval_servo.hpp>

namespace slvs::inline verify {

struct ServoShapeOptions {
  int rays = 192;
  // The decay demanded, as a fraction of the largest common one (0.5 certified nothing on a
  // central cell of the target box, 0.9 certified 4e-4: docs/certify.md section 3).
  double mu_fraction = 0.9;
  int rounds = 6;  // shapes at most, each with the decrease failures of the ones before
  unsigned seed = 1;
};

struct ServoShapeResult {
  Eigen::Matrix3d P = Eigen::Matrix3d::Identity();
  double mu = 0.0;      // the decay rate demanded (mu_fraction * mu*)
  double mu_max = 0.0;  // mu*
  int excluded = 0;     // excluded points of the last SDP
  int sdps = 0;         // SDPs solved in all
  std::string detail;
};

ServoShapeResult servo_sdp_P(const std::vector<Eigen::MatrixXd>& linearisations);

ServoShapeResult servo_shape_P(const ServoIntervalModel& model, const Box& parameters,
                               const std::vector<Eigen::MatrixXd>& linearisations,
                               const Box& search, const ServoShapeOptions& options = {});

}  // namespace slvs::inline verify
