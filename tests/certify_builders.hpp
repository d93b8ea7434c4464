// Parameter boxes of the certification tests.
#pragma once

#include <vector>

#include <slvs/verify/certify_servo.hpp>

namespace slvs::testing {

// Focal scales fx, fy in [1 - focal, 1 + focal], principal-point offsets u0, v0 in
// [-pixels, pixels] px (the target box: focal 0.1, pixels 10).
inline std::vector<ServoParameterRange> calibration_box(double focal, double pixels) {
  return {{ServoParameter::kFxScale, 1.0 - focal, 1.0 + focal},
          {ServoParameter::kFyScale, 1.0 - focal, 1.0 + focal},
          {ServoParameter::kU0Offset, -pixels, pixels},
          {ServoParameter::kV0Offset, -pixels, pixels}};
}

}  // namespace slvs::testing
