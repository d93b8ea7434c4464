// Independent re-verification of a servo certificate (certificate.json, docs/certify.md).
//
// A separate code path from the certifier (certify.cpp, certify_servo.cpp, interval_servo.cpp):
// other interval arithmetic (MPFI: MPFR bounds with directed rounding, instead of FastInterval
// over Boost.Interval with the FPU rounding upward), its own tree reader, claims, V enclosure and
// positive-definiteness test. Two enclosures, each sound on its own, a claim holding when either
// proves it:
//   - Taylor models over MPFI (the first- and second-order model algebra of interval_taylor.hpp
//     and interval_taylor2.hpp, instantiated on MpfiInterval): the parameter-only stage as
//     first-order models in p with a remainder from second-order models on K^m sub-boxes
//     (cached per parameter box), the loop as first-order models in (x, p), d/dx by autodiff
//     over them;
//   - the natural extension intersected with the mean-value form g(z_c) + grad g(Z) (Z - z_c),
//     grad g by forward-mode autodiff over MPFI intervals.
// Shared with the certifier: the loop formulas (interval_servo_loop.hpp, the same model code the
// simulator runs), the Taylor-model algebra (templated over the interval type) and the model
// pieces built on it (interval_servo_models.hpp: the stage over sub-boxes, the slope form of e).
//
// What it checks, from the certificate's scenario (rebuilt from scenario_toml), parameter box,
// candidate (P, x*), levels c > eps, and the two partition trees:
//   - each tree, read in preorder, tiles its root; the listed boxes equal the tree's leaves;
//   - the shell root's parameter part is the parameter box; the local root's too, and its state
//     part H lies inside the shell root's state part; V's centre is x_d;
//   - every shell leaf: outside (V > c), inner (its states in H, and V < eps unless eps >= c),
//     decrease (dV/dt < 0, every validity margin > 0, and V > eps or its states in H); a leaf
//     touching the state boundary of the root is outside;
//   - every local leaf: local (the loop valid and -(P J + J' P)/2 positive definite, J = df/dx)
//     or outside (V > eps): the local claim is about {V <= eps}, convex and holding x_d;
//   - the equilibrium: with s* taught, x_d (the desired plane) lies in H (e(x_d; p) = 0 for all p
//     by construction); certificates with s* from the model are refused (not supported).
// A leaf that fails is bisected (widest relative dimension) up to max_depth levels; it passes
// when all its pieces do (sound: the claims are pointwise). The quadratic candidate only.
#pragma once

#include <string>
#include <vector>

namespace slvs {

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
};

struct CheckResult {
  bool ok = false;
  std::vector<std::string> failures;  // one line each (the first max_failures)
  long failed = 0;                    // leaves (or conditions) that failed
  long shell_leaves = 0, local_leaves = 0;
  long evaluations = 0;  // boxes evaluated, pieces included
  double seconds = 0.0;
};

// Throws std::runtime_error (one line naming the field) for a malformed certificate.
CheckResult check_certificate(const std::string& certificate_json,
                              const CheckOptions& options = {});

}  // namespace slvs
