// Independent re-verification of a certificate (certificate.json, docs/certify.md section 7).
//
// Two formats: "slvs-certificate-1" (one V over the whole parameter box) and
// "slvs-cell-certificate-1" (the box cut into cells, each a "slvs-certificate-1" of its own:
// check_cells.hpp). Two kinds of system: "servo_planar" (the reduced planar servo loop, rebuilt
// from the certificate's scenario_toml) and "polynomial" (a polynomial vector field written in the
// certificate). A separate code path from the certifier (certify.cpp, certify_servo.cpp,
// interval_servo.cpp): other interval arithmetic (MPFI: MPFR bounds with directed rounding,
// instead of FastInterval over Boost.Interval with the FPU rounding upward), its own certificate
// reader, verdict enums, claims, V enclosure and positive-definiteness test
// (check_common.hpp), and its own list of the systems the proof covers. Shared with the
// certifier (docs/certify.md section 7 lists it): the servo loop's formulas
// (interval_servo_loop.hpp, the model code) and the Taylor-model algebra; both are tested against
// oracles of their own, and every leaf is also sampled by the full-pose simulator in double
// precision: a rate outside the leaf's enclosure rejects the certificate.
//
// What a passed check proves (the quadratic candidate V = (x - x*)' P (x - x*), levels c, eps):
// for every parameter p of the box, every state x of the shell root with V(x) <= c stays in
// {V <= c}, keeps every validity margin > 0 (servo: every spot in front of the camera, not
// grazing, inside the image) and converges to x* = the system's equilibrium, for the system the
// certificate names (servo: the reduced continuous planar loop of that scenario). It proves
// nothing about distortion, saturation, adaptive gains, other surfaces, discrete time or any
// system the checker refuses (servo_refusal, check_servo.cpp), nor about starts outside
// {V <= c}.
#pragma once

#include <string>
#include <vector>

namespace slvs::inline checker {

struct CheckOptions {
  int max_depth = 6;  // bisection levels for a leaf that fails as a whole
  // For local leaves, which the certifier makes large (its Taylor-model Jacobian is tighter
  // than this checker's mean-value one, which needs the pieces).
  int max_local_depth = 12;
  // Sub-boxes per parameter for the remainder of the parameter-only stage's models.
  int stage_subdivisions = 2;
  int threads = 0;                     // 0: OpenMP default
  bool progress = false;               // lines on stderr
  int max_failures = 10;               // failures listed
  bool stop_at_first_failure = false;  // skip the remaining leaves after a failure
  // Points of each leaf (its centre, then pseudo-random ones from the leaf's index) at which the
  // system's double-precision oracle must fall inside the leaf's enclosures.
  int samples_per_leaf = 2;
  // For tests of the checker only: each switches one of its tests off (then accepted as if
  // proved), so that the negative suite can show it would fail without it. Never set in the CLI.
  bool skip_decrease_test = false;      // dV/dt < 0 on decrease leaves
  bool skip_definiteness_test = false;  // -(P J + J' P)/2 positive definite on local leaves
};

struct CheckResult {
  bool ok = false;
  std::vector<std::string> failures;  // one line each (the first max_failures)
  long failed = 0;                    // leaves (or conditions) that failed
  long shell_leaves = 0, local_leaves = 0;
  long evaluations = 0;  // boxes evaluated, pieces included
  long samples = 0;      // oracle points compared with the enclosures
  std::string system;    // "servo_planar" or "polynomial"
  double seconds = 0.0;
};

// Throws std::runtime_error (one line naming the field) for a malformed certificate.
CheckResult check_certificate(const std::string& certificate_json,
                              const CheckOptions& options = {});

}  // namespace slvs::inline checker
