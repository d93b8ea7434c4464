// A counterexample of a servo certification (a start x and parameters p that the falsification
// found) re-examined by the full-pose simulator, which shares none of the reduced loop's
// formulas: the system is rebuilt from the model's scenario with its parameters set to p
// (ServoIntervalModel::scenario_with), the camera put at the pose whose true plane is x
// (servo/plane_rate.hpp).
// The falsification stops where a margin or dV/dt crosses 0, so the check steps just past it,
// along the ray from x*: at x* + (1 + t)(x - x*), t = 0, 1e-7, 4e-7, ..., 4^10 1e-7 (V grows by
// at most 1.22 times), the first point where
//   the simulator loses a spot (evaluate_pose invalid; both kinds: a lost spot refutes the
//   claim as well), or
//   (decrease) the full-pose rate f gives dV/dt = 2 (x - x*)' P f above the rate's error
//   (1e-7 (1 + |f|) per component, as the checker's samples allow).
// A confirmed counterexample at V = v refutes every claim of this V at a level c >= v: a spot is
// lost in {V <= c}, or V rises at a point of it. The certifier reports the smallest confirmed v.
#pragma once

#include <slvs/verify/certify.hpp>
#include <slvs/verify/certify_servo.hpp>

namespace slvs::inline verify {

// Never throws for a bad counterexample (a start with no pose, a system that cannot be built):
// it is then not confirmed and `detail` says why.
CounterexampleCheck check_counterexample_full_pose(const ServoIntervalModel& model,
                                                   const ServoCandidate& candidate,
                                                   const Counterexample& counterexample);

}  // namespace slvs::inline verify
