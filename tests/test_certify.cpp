// Certification by branch and bound (verify/certify.hpp): known answers on textbook vector
// fields, then the servo (verify/certify_servo.hpp): the decoupled set with L* and taught s*
// under focal and principal-point errors (the target box, disabled: not met; a smaller
// box, met), and 10,000 full-pose simulations from the certified set, every parameter drawn
// from the box, all converging. The CLI and the independent checker: test_certify_cli.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <slvs/parallel/analysis_error.hpp>
#include <slvs/verify/certify.hpp>

namespace slvs {
namespace {

// dx/dt = -x + x^3, V = x^2: dV/dt = -2 x^2 (1 - x^2) < 0 exactly on 0 < |x| < 1, so the largest
// certifiable level is c -> 1 (not reached: dV/dt = 0 at x = 1).
struct Cubic {
  template <class T>
  Eigen::Matrix<T, -1, 1> operator()(const Eigen::Matrix<T, -1, 1>& x,
                                     const Eigen::Matrix<T, -1, 1>&) const {
    Eigen::Matrix<T, -1, 1> f(1);
    f(0) = -x(0) + x(0) * x(0) * x(0);
    return f;
  }
};

// Parrilo's thesis (2000), example 7.2 (after Vannelli and Vidyasagar): dx/dt = -x + y,
// dy/dt = 0.1 x - 2 y - x^2 - 0.1 x^3, V = x^2 + y^2: the largest level set of V on which
// dV/dt < 0 is c = 2.66673^2 (about 7.1115), found there by sum-of-squares programming.
struct Parrilo {
  template <class T>
  Eigen::Matrix<T, -1, 1> operator()(const Eigen::Matrix<T, -1, 1>& z,
                                     const Eigen::Matrix<T, -1, 1>&) const {
    const T& x = z(0);
    const T& y = z(1);
    Eigen::Matrix<T, -1, 1> f(2);
    f(0) = -x + y;
    f(1) = T(0.1) * x - T(2.0) * y - x * x - T(0.1) * x * x * x;
    return f;
  }
};

Box interval_box(std::initializer_list<std::pair<double, double>> bounds) {
  Eigen::VectorXd lo(bounds.size()), hi(bounds.size());
  int i = 0;
  for (const auto& [l, h] : bounds) lo(i) = l, hi(i) = h, ++i;
  return Box(lo, hi);
}

// The field `f` on the search box, without parameters, with V = |x|^2 (P = I, centred at 0).
template <class F>
std::unique_ptr<VectorFieldProblem> problem_without_parameters(F f, const Box& search) {
  const int n = search.dim();
  return VectorFieldProblem::make(f, search, Box(), Eigen::MatrixXd::Identity(n, n),
                                  Eigen::VectorXd::Zero(n));
}

// A work budget (reproducible, unlike a time budget), the level searched from 0.1 % below the
// falsification bound.
CertifyOptions known_answer_options(long work_budget) {
  CertifyOptions opt;
  opt.work_budget = work_budget;
  opt.level_margin = 1e-3;
  return opt;
}

// The options a user sets are checked by the library, before any work, with the option named.
TEST(CertifyOptions, BadValuesAreRefusedBeforeAnyWork) {
  const double nan = std::nan("");
  const std::vector<std::pair<std::function<void(CertifyOptions&)>, std::string>> cases = {
      {[](CertifyOptions& o) { o.budget_seconds = 0; }, "--budget: must be a positive number"},
      {[&](CertifyOptions& o) { o.budget_seconds = nan; }, "--budget: must be a positive number"},
      {[](CertifyOptions& o) { o.work_budget = -1; }, "--max-boxes: must be > 0"},
      {[](CertifyOptions& o) { o.threads = -2; }, "--threads: must be >= 0"},
      {[](CertifyOptions& o) { o.level = 0.0; }, "--level: must be > 0"},
      {[&](CertifyOptions& o) { o.level = nan; }, "--level: must be > 0"},
      {[](CertifyOptions& o) { o.eps = -1e-3; }, "--eps: must be > 0"},
  };
  EXPECT_NO_THROW(check_certify_options(known_answer_options(100)));
  for (const auto& [spoil, message] : cases) {
    CertifyOptions o = known_answer_options(100);
    spoil(o);
    try {
      check_certify_options(o);
      ADD_FAILURE() << "accepted: " << message;
    } catch (const AnalysisError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
    const auto problem = problem_without_parameters(Cubic{}, interval_box({{-2.0, 2.0}}));
    EXPECT_THROW((void)certify(*problem, o), AnalysisError) << message;
  }
}

TEST(CertifyKnownAnswers, CubicReachesNearlyOneAndNeverOne) {
  auto problem = problem_without_parameters(Cubic{}, interval_box({{-3.0, 3.0}}));
  const CertifyResult r = certify(*problem, known_answer_options(200'000));
  ASSERT_EQ(r.verdict, CertifyVerdict::kCertified) << r.detail;
  EXPECT_GE(r.level, 0.95);
  EXPECT_LT(r.level, 1.0);
  // The falsification found the boundary x = +-1.
  EXPECT_NEAR(r.falsification_bound, 1.0, 1e-6);
  EXPECT_EQ(r.equilibrium.method, EquilibriumProof::kExact);
  std::printf("cubic: c = %.9f, eps = %.3g, %ld boxes, %ld leaves, %.3f s\n", r.level, r.eps,
              r.stats.shell_boxes, r.stats.leaves, r.stats.seconds_total);
}

TEST(CertifyKnownAnswers, CubicRefusesALevelAboveOne) {
  auto problem = problem_without_parameters(Cubic{}, interval_box({{-3.0, 3.0}}));
  CertifyOptions opt = known_answer_options(200'000);  // a work budget, not the 60 s default
  opt.level = 1.1;
  const CertifyResult r = certify(*problem, opt);
  EXPECT_EQ(r.verdict, CertifyVerdict::kRefused);
  EXPECT_NE(r.detail.find("counterexample"), std::string::npos) << r.detail;
  // A level below one is accepted.
  opt.level = 0.9;
  const CertifyResult ok = certify(*problem, opt);
  EXPECT_EQ(ok.verdict, CertifyVerdict::kCertified) << ok.detail;
  EXPECT_EQ(ok.level, 0.9);
}

TEST(CertifyKnownAnswers, ParriloWithinTwoPercentBelow) {
  const double c_true = 2.66673 * 2.66673;  // 7.1114...
  auto problem = problem_without_parameters(Parrilo{}, interval_box({{-5.0, 5.0}, {-5.0, 5.0}}));
  const CertifyResult r = certify(*problem, known_answer_options(400'000));
  ASSERT_EQ(r.verdict, CertifyVerdict::kCertified) << r.detail;
  // 2.66673 is rounded to 6 digits: allow that rounding above (2 * 5e-6 relative).
  EXPECT_LE(r.level, c_true * (1.0 + 1e-5));
  EXPECT_GE(r.level, 0.98 * c_true);
  std::printf(
      "parrilo: c = %.6f (sqrt %.6f), falsification bound %.6f, eps = %.3g, %ld boxes, "
      "%ld leaves, %.3f s\n",
      r.level, std::sqrt(r.level), r.falsification_bound, r.eps, r.stats.shell_boxes,
      r.stats.leaves, r.stats.seconds_total);
  // Every leaf of the partition carries a verdict and they tile the root.
  const auto leaves = r.shell.leaves();
  EXPECT_EQ(long(leaves.size()), r.stats.leaves);
}

}  // namespace
}  // namespace slvs

#include <atomic>
#include <cstdlib>
#include <mutex>
#include <random>
#include <thread>

#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/servo/simulate.hpp>
#include <slvs/verify/certify_servo.hpp>

#include "certify_builders.hpp"
#include "scenario_builders.hpp"

namespace slvs {
namespace {

using testing::calibration_box;

// A work budget (boxes), never a time budget: the verdict is the same on any machine.
ServoCertificate certify_box(double focal, double pixels, long work, double level = 0.0) {
  ServoCertifyOptions opt;
  opt.certify.work_budget = work;
  if (level > 0) opt.certify.level = level;
  return certify_servo(testing::decoupled_taught_scenario(), calibration_box(focal, pixels), opt);
}

void print(const char* name, const ServoCertificate& cert) {
  const CertifyResult& r = cert.result;
  std::printf(
      "%s: %s (%s) c = %.6g, eps = %.3g, falsification bound %.6g, %ld boxes (%ld leaves: "
      "%ld outside, %ld inner, %ld decrease), %ld local, work %ld, %.2f s (falsification %.2f, "
      "local %.2f, b&b %.2f)\n",
      name, to_string(r.verdict), r.detail.c_str(), r.level, r.eps, r.falsification_bound,
      r.stats.shell_boxes, r.stats.leaves, r.stats.outside, r.stats.inner, r.stats.decrease,
      r.stats.local, r.stats.work, cert.seconds, r.stats.seconds_falsification,
      r.stats.seconds_local, r.stats.seconds_branch_and_bound);
}

void expect_full_pose_soundness(const ServoCertificate& cert,
                                const std::vector<ServoParameterRange>& ranges);

// The target: focal scale in [0.9, 1.1], principal-point offsets in [-10, 10] px, the
// decoupled set with taught s* and L*, at the fixed level c = 0.001 (|alpha|, |beta| up to
// 3.3 deg, |gamma - gamma_d| up to 2.7 cm). The parameter box is cut into cells first (845),
// and the local check alone proves {V <= c}: sym(P J) < 0 on every box meeting it. Measured:
// 47.9 s with `slvs certify --threads 2` (bench_certify has the timing; no time is asserted
// here). Before the cells and the level set rule it was not certified at any level tried.
TEST(CertifyServo, DecoupledTaughtUnderCalibrationErrors) {
  const ServoCertificate cert = certify_box(0.1, 10.0, 20'000'000, 0.001);
  print("decoupled [0.9, 1.1] x [-10, 10] px", cert);
  ASSERT_EQ(cert.result.verdict, CertifyVerdict::kCertified) << cert.result.detail;
  EXPECT_EQ(cert.result.level, 0.001);
  EXPECT_GT(cert.result.stats.parameter_cells, 100);
  EXPECT_EQ(cert.result.equilibrium.method, EquilibriumProof::kByConstruction);
  // The local tree covers H x P and its leaves are local or outside {V <= eps}.
  EXPECT_GT(cert.result.local.count(BoxVerdict::kLocal), 0);
  EXPECT_EQ(
      cert.result.local.count(BoxVerdict::kLocal) + cert.result.local.count(BoxVerdict::kOutside),
      long(cert.result.local.leaves().size()));
  // The claim, on the full-pose plant, every parameter drawn from the target box.
  expect_full_pose_soundness(cert, calibration_box(0.1, 10.0));
}

// Focal scale +-0.5 %, principal point +-0.5 px, at the level c = 0.008 (the falsification
// bound is about 0.034: a spot reaches the image border there).
TEST(CertifyServo, DecoupledTaughtUnderSmallCalibrationErrors) {
  const ServoCertificate cert = certify_box(0.005, 0.5, 2'000'000, 0.008);
  print("decoupled [0.995, 1.005] x [-0.5, 0.5] px", cert);
  ASSERT_EQ(cert.result.verdict, CertifyVerdict::kCertified) << cert.result.detail;
  EXPECT_GT(cert.result.level, cert.result.eps);
  EXPECT_LE(cert.result.level, cert.result.falsification_bound);
  EXPECT_EQ(cert.result.equilibrium.method, EquilibriumProof::kByConstruction);
  EXPECT_EQ(cert.result.stats.work_budget, 2'000'000);
  EXPECT_LE(cert.result.stats.work, 2'000'000 + 2 * 32);  // checked once per batch of 32
}

// The largest level within a work budget: the ladder climbs to the rung below the falsification
// bound (a spot reaching the image border).
// * +-0.5 %, +-0.5 px: the shell's splitting rule decides whether it gets there. When the
//   parameters took a share of the Taylor remainder by their width alone, they were split high
//   in the tree and this run stopped at 0.1 of the bound after 98k boxes.
// * +-2 %, +-2 px (a fifth of the target's widths): measured 0.0325 of 0.0328 with 10k shell
//   boxes; with first-order models of the parameter-only stage it reached 0.0033 within 40 s.
TEST(CertifyServo, LadderReachesTheFalsificationBound) {
  struct Case {
    const char* name;
    double focal, pixels;
    long max_shell_boxes;
  };
  for (const Case& k :
       {Case{"decoupled [0.995, 1.005] x [-0.5, 0.5] px, ladder", 0.005, 0.5, 50000},
        Case{"decoupled [0.98, 1.02] x [-2, 2] px, ladder", 0.02, 2.0, 100000}}) {
    const ServoCertificate cert = certify_box(k.focal, k.pixels, 400'000);
    print(k.name, cert);
    ASSERT_EQ(cert.result.verdict, CertifyVerdict::kCertified)
        << k.name << ": " << cert.result.detail;
    EXPECT_GE(cert.result.level, 0.85 * cert.result.falsification_bound) << k.name;
    EXPECT_LE(cert.result.level, cert.result.falsification_bound) << k.name;
    EXPECT_LT(cert.result.stats.shell_boxes, k.max_shell_boxes) << k.name;
  }
}

// The choice of P on a corner cell of the target box (fx, fy in [0.9, 0.92], u0, v0 in
// [-10, -8] px). There the centre's Lyapunov P decays on every sampled linearisation, so "auto"
// keeps it, but on its level sets V barely decreases along +gamma for some p
// (tests/test_enclosure_width.cpp). Measured here with a work budget of 30,000 boxes:
// * default cap of 4,096 parameter cells: auto c = 3.7e-5, its probes splitting the parameters
//   to the cap (50 s, 46 s of it in the local check); robust c = 7.9e-4 (3 s);
// * cap of 256 cells (this test, so that it stays short): auto c = 6.0e-4, robust 7.9e-4.
// So the robust P is better here, but most of the factor at the default cap comes from the
// partition, which over-splits with the centre's P.
TEST(CertifyServo, RobustPChoiceOnACornerCellOfTheTargetBox) {
  const std::vector<ServoParameterRange> cell = {{ServoParameter::kFxScale, 0.9, 0.92},
                                                 {ServoParameter::kFyScale, 0.9, 0.92},
                                                 {ServoParameter::kU0Offset, -10.0, -8.0},
                                                 {ServoParameter::kV0Offset, -10.0, -8.0}};
  auto run = [&](PChoice choice) {
    ServoCertifyOptions opt;
    opt.p_choice = choice;
    opt.certify.work_budget = 30'000;
    opt.certify.max_parameter_cells = 256;
    return certify_servo(testing::decoupled_taught_scenario(), cell, opt);
  };
  const ServoCertificate automatic = run(PChoice::kAuto), robust = run(PChoice::kRobust);
  print("corner cell, auto P", automatic);
  print("corner cell, robust P", robust);
  EXPECT_EQ(automatic.P_method, "lyapunov");
  EXPECT_EQ(robust.P_method, "robust_lyapunov");
  EXPECT_LT(robust.decay_rate, automatic.decay_rate);
  ASSERT_EQ(robust.result.verdict, CertifyVerdict::kCertified) << robust.result.detail;
  EXPECT_GT(robust.result.level, automatic.result.level);
  EXPECT_LE(robust.result.level, robust.result.falsification_bound);
}

// The budget also bounds the local check: on the target box its first proof (eps = 1e-4 c)
// needs a box per parameter cell (about 700 cells) and more, and with a work budget of 200 boxes
// the run stops there and says so, after the same work on any machine.
TEST(CertifyServo, TheBudgetBoundsTheLocalCheck) {
  const ServoCertificate cert = certify_box(0.1, 10.0, 200);
  EXPECT_EQ(cert.result.verdict, CertifyVerdict::kFailed);
  EXPECT_NE(cert.result.detail.find("work budget ended in the local stability check"),
            std::string::npos)
      << cert.result.detail;
  EXPECT_GT(cert.result.stats.work, 200);
  EXPECT_LE(cert.result.stats.work, 200 + 32);  // checked once per batch of 32 boxes
}

// The branch and bound evaluates batches in parallel and decides them in order: with a work
// budget the result is the same on 1 and 2 threads, box for box, and so is the certificate,
// byte for byte (the ladder, whose rungs the budget cuts).
TEST(CertifyServo, ResultDoesNotDependOnTheThreadCount) {
  CertifyResult results[2];
  std::string certificates[2];
  for (int t = 0; t < 2; ++t) {
    ServoCertifyOptions opt;
    opt.certify.work_budget = 60'000;
    opt.certify.threads = t + 1;
    const ServoCertificate cert =
        certify_servo(testing::decoupled_taught_scenario(), calibration_box(0.01, 1.0), opt);
    results[t] = cert.result;
    certificates[t] = certificate_json(cert);
    ASSERT_EQ(results[t].verdict, CertifyVerdict::kCertified) << results[t].detail;
  }
  EXPECT_EQ(certificates[0], certificates[1]);
  EXPECT_EQ(results[1].stats.threads, 2);
  EXPECT_EQ(results[0].level, results[1].level);
  EXPECT_EQ(results[0].eps, results[1].eps);
  EXPECT_EQ(results[0].stats.shell_boxes, results[1].stats.shell_boxes);
  EXPECT_EQ(results[0].stats.local_boxes, results[1].stats.local_boxes);
  EXPECT_EQ(results[0].stats.leaves, results[1].stats.leaves);
  EXPECT_EQ(results[0].stats.decrease, results[1].stats.decrease);
  EXPECT_EQ(results[0].stats.max_depth, results[1].stats.max_depth);
  EXPECT_EQ(results[0].shell.count(BoxVerdict::kDecrease),
            results[1].shell.count(BoxVerdict::kDecrease));
}

// Soundness: random starts inside the certified set (V <= c within the root box), every
// parameter drawn from the box, simulated with the FULL-POSE model: all converge.
void expect_full_pose_soundness(const ServoCertificate& cert,
                                const std::vector<ServoParameterRange>& ranges) {
  const Box root = cert.result.shell.root.head(3);
  const Eigen::Matrix3d P = cert.candidate.P;
  const Eigen::Vector3d xs = cert.candidate.center;
  const double c = cert.result.level;
  const int starts = std::getenv("SLVS_SOUNDNESS_STARTS")
                         ? std::atoi(std::getenv("SLVS_SOUNDNESS_STARTS"))
                         : 10000;
  std::atomic<int> next{0}, converged{0}, failed{0};
  std::mutex mutex;
  std::string first_failure;
  auto worker = [&](unsigned) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (;;) {
      const int k = next++;
      if (k >= starts) return;
      std::mt19937_64 rng(100 + k);  // start k's draws, whichever thread runs it
      Eigen::Vector3d x;
      do {
        for (int i = 0; i < 3; ++i) x(i) = root.lo(i) + u(rng) * (root.hi(i) - root.lo(i));
      } while ((x - xs).dot(P * (x - xs)) > c);
      Scenario s = testing::decoupled_taught_scenario();
      s.simulation.mode = SimulationMode::kContinuous;
      s.simulation.t_final = 40.0;  // from |e| ~ 0.05 to 1e-6 at a rate ~ the gain
      s.simulation.rtol = 1e-7;
      s.simulation.atol = 1e-9;
      for (const auto& r : ranges)
        s = with_scenario_number(s, servo_parameter_key(r.parameter),
                                 r.lower + u(rng) * (r.upper - r.lower));
      const ServoSystem sys = build_servo_system(s);
      SimulationOptions so;
      so.plant = PlantKind::kFullPose;
      so.record_samples = false;
      const SimulationResult res = simulate(sys, so, pose_for_plane(sys, x));
      if (res.summary.converged) {
        ++converged;
      } else {
        ++failed;
        std::lock_guard<std::mutex> lock(mutex);
        if (first_failure.empty())
          first_failure = std::string(to_string(res.summary.reason)) + " " + res.summary.detail +
                          " t " + std::to_string(res.summary.t_final) + " error " +
                          std::to_string(res.summary.final_error_norm) + " from x = (" +
                          std::to_string(x(0)) + ", " + std::to_string(x(1)) + ", " +
                          std::to_string(x(2)) + ")";
      }
    }
  };
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < 2; ++t) threads.emplace_back(worker, 100 + t);
  for (auto& t : threads) t.join();
  std::printf("soundness: %d/%d full-pose starts converged (c = %.4g)\n", converged.load(), starts,
              c);
  EXPECT_EQ(failed.load(), 0) << first_failure;
  EXPECT_EQ(converged.load(), starts);
}

TEST(CertifyServo, SoundnessFullPoseSimulationsFromTheCertifiedSet) {
  const ServoCertificate cert = certify_box(0.005, 0.5, 2'000'000, 0.008);
  ASSERT_EQ(cert.result.verdict, CertifyVerdict::kCertified) << cert.result.detail;
  expect_full_pose_soundness(cert, calibration_box(0.005, 0.5));
}

}  // namespace
}  // namespace slvs
