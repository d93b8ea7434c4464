// The falsification's counterexamples re-examined by the full-pose simulator
// (verify/counterexample_check.hpp): the real ones are confirmed, at the V the falsification
// reported (validity: within the push past the image border), and forged ones are not.
#include <gtest/gtest.h>

#include <cmath>

#include <slvs/verify/certify_servo.hpp>
#include <slvs/verify/counterexample_check.hpp>

#include "certify_builders.hpp"
#include "scenario_builders.hpp"

namespace slvs {
namespace {

using testing::calibration_box;

// The target box (+-10 %, +-10 px); a small work budget, since only the falsification
// (which the budget does not bound) matters here.
const ServoCertificate& target_certificate() {
  static const ServoCertificate cert = [] {
    ServoCertifyOptions opt;
    opt.certify.work_budget = 2000;
    return certify_servo(testing::decoupled_taught_scenario(), calibration_box(0.1, 10.0), opt);
  }();
  return cert;
}

TEST(CounterexampleCheck, TheFalsificationBoundIsConfirmedByTheFullPoseSimulator) {
  const ServoCertificate& cert = target_certificate();
  const CertifyResult& r = cert.result;
  ASSERT_FALSE(r.counterexamples.empty());
  ASSERT_EQ(cert.counterexample_checks.size(), r.counterexamples.size());
  bool validity_seen = false;
  for (std::size_t k = 0; k < r.counterexamples.size(); ++k) {
    const Counterexample& c = r.counterexamples[k];
    const CounterexampleCheck& check = cert.counterexample_checks[k];
    EXPECT_TRUE(check.confirmed) << check.detail;
    if (c.kind == CounterexampleKind::kValidity) {
      validity_seen = true;
    }
    // Confirmed at the start or just past it: at most (1 + 4^10 1e-7)^2 = 1.22 times its V.
    EXPECT_GE(check.V, c.V * (1 - 1e-12));
    EXPECT_LE(check.V, c.V * 1.22);
  }
  EXPECT_TRUE(validity_seen);
  ASSERT_TRUE(std::isfinite(cert.confirmed_bound));
  EXPECT_GE(cert.confirmed_bound, r.falsification_bound * (1 - 1e-12));
  EXPECT_LE(cert.confirmed_bound, r.falsification_bound * 1.22);
}

// Forged counterexamples: a start near x* (where V decreases and every spot is seen) labelled
// either way is not confirmed; the check can fail.
TEST(CounterexampleCheck, ForgedCounterexamplesAreNotConfirmed) {
  const ServoCertificate& cert = target_certificate();
  const ServoIntervalModel model(testing::decoupled_taught_scenario(),
                                 {ServoParameter::kFxScale, ServoParameter::kFyScale,
                                  ServoParameter::kU0Offset, ServoParameter::kV0Offset});
  Counterexample forged;
  forged.z = Eigen::VectorXd::Zero(7);
  forged.z.head<3>() = cert.candidate.center + Eigen::Vector3d(0.01, -0.01, 0.005);
  forged.z.tail<4>() << 1.05, 0.95, 5.0, -5.0;
  for (const CounterexampleKind kind :
       {CounterexampleKind::kDecrease, CounterexampleKind::kValidity}) {
    forged.kind = kind;
    const CounterexampleCheck check = check_counterexample_full_pose(model, cert.candidate, forged);
    EXPECT_FALSE(check.confirmed) << to_string(kind) << ": " << check.detail;
    if (kind == CounterexampleKind::kDecrease) {
      EXPECT_LT(check.Vdot, 0.0);
    }
  }
  // A start that is no plane is not checked, and says why.
  forged.z.head<3>() << std::nan(""), 0.0, 0.5;
  const CounterexampleCheck none = check_counterexample_full_pose(model, cert.candidate, forged);
  EXPECT_FALSE(none.confirmed);
  EXPECT_FALSE(none.detail.empty());
}

}  // namespace
}  // namespace slvs
