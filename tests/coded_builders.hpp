// Helpers shared by the coded structured-light tests (test_projector, test_pattern_render,
// test_time_code, test_scan).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <stdexcept>
#include <string>

#include <slvs/coded/projector.hpp>

namespace slvs::testing {

// A projector at `position` (camera frame) whose optical axis passes through `target`, its x axis
// as close to the camera's as possible.
inline Projector<double> aimed_projector(const PinholeCamera<double>& lens,
                                         const Eigen::Vector3d& position,
                                         const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - position).normalized();
  const Eigen::Vector3d x = (Eigen::Vector3d::UnitX() - z * z.x()).normalized();
  Pose<double> pose;
  pose.R.col(0) = x;
  pose.R.col(1) = z.cross(x);
  pose.R.col(2) = z;
  pose.p = position;
  return {lens, pose};
}

// The message of the std::invalid_argument `f` throws, "" when it throws nothing (any other
// exception escapes and fails the test).
inline std::string invalid_argument_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace slvs::testing
