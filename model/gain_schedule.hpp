// The controller's gain lambda as a function of the error e (docs/math.md, control law;
// scenario keys controller.gain, controller.gain_at_zero, controller.gain_slope_at_zero):
//   adaptive (gain_at_zero > gain):
//     lambda(e) = (l0 - l_inf) exp(-(l0' / (l0 - l_inf)) |e|) + l_inf,
//     l_inf = gain, l0 = gain_at_zero, l0' = gain_slope_at_zero: lambda(0) = l0, slope -l0' at 0,
//     lambda -> l_inf for large |e|;
//   constant otherwise: gain_at_zero when it is > 0 (and <= gain), else gain.
// One schedule for the simulator (servo/closed_loop.hpp, any scalar) and the certifier's nominal
// gain (verify/interval_servo.cpp, which refuses the adaptive case).
#pragma once

#include <cmath>

#include <slvs/model/types.hpp>

namespace slvs::inline model {

struct GainSchedule {
  double gain = 1.0;          // l_inf
  double gain_at_zero = 0.0;  // l0 (0: constant gain)
  double slope_at_zero = 0.0;

  bool adaptive() const { return gain_at_zero > 0 && gain_at_zero > gain; }
  // lambda(0).
  double at_zero() const { return gain_at_zero > 0 ? gain_at_zero : gain; }
  // lambda(e); |e| is computed only when the gain is adaptive.
  template <class S>
  S at(const VecX<S>& e) const {
    using std::exp;
    using std::sqrt;
    if (adaptive()) {
      const double span = gain_at_zero - gain;
      return S(span) * exp(-S(slope_at_zero / span) * sqrt(e.squaredNorm())) + S(gain);
    }
    return S(at_zero());
  }
};

}  // namespace slvs::inline model
