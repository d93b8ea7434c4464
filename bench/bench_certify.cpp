// Certification of the decoupled set with L* and s* taught (verify/certify_servo.hpp) under
// a box of calibration errors: focal scales fx, fy in [1 - 0.1 s, 1 + 0.1 s], principal point
// offsets u0, v0 in [-10 s, 10 s] px, s the fraction of the target box (s = 1: +-10 %,
// +-10 px). Counters: boxes evaluated by the branch and bound (shell, local), leaves, the
// level c (fixed at 0.001, the level certified at the target, so that the work, not the level,
// varies with the width), the parameter cells of the partition, the parameter boxes met
// (cells and their ancestors), threads and certified (1 / 0). Arguments: s x 1000, threads (the
// result does not depend on them; the time does). BM_CheckCertificate: the independent checker
// (check_certificate.hpp) on the certificate of the same box, certified first (untimed); counter
// vs_certify = its time / the certification's (seconds_total of the same run). Run:
//   build/bench/bench_certify --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <chrono>

#include <slvs/checker/check_certificate.hpp>
#include <slvs/servo/closed_loop.hpp>
#include <slvs/verify/certify_servo.hpp>
#include <slvs/verify/interval_servo.hpp>

namespace {

using namespace slvs;

ServoCertificate certify_box(double s, int threads) {
  Scenario scenario;
  scenario.task.features = FeatureSetKind::kDecoupled;
  scenario.task.desired = DesiredSource::kTaught;
  scenario.controller.interaction = InteractionChoice::kDesired;
  scenario.task.initial_position = Eigen::Vector3d(0.0, 0.0, -0.7);
  const std::vector<ServoParameterRange> box = {
      {ServoParameter::kFxScale, 1 - 0.1 * s, 1 + 0.1 * s},
      {ServoParameter::kFyScale, 1 - 0.1 * s, 1 + 0.1 * s},
      {ServoParameter::kU0Offset, -10 * s, 10 * s},
      {ServoParameter::kV0Offset, -10 * s, 10 * s}};
  ServoCertifyOptions opt;
  opt.certify.budget_seconds = 600;
  opt.certify.level = 0.001;
  opt.certify.threads = threads;
  return certify_servo(scenario, box, opt);
}

void BM_CertifyDecoupled(benchmark::State& state) {
  const double s = double(state.range(0)) / 1000.0;
  const int threads = int(state.range(1));
  ServoCertificate cert;
  for (auto _ : state) cert = certify_box(s, threads);
  const CertifyResult& r = cert.result;
  state.counters["width_fraction"] = s;
  state.counters["certified"] = r.verdict == CertifyVerdict::kCertified ? 1 : 0;
  state.counters["level"] = r.level;
  state.counters["shell_boxes"] = double(r.stats.shell_boxes);
  state.counters["local_boxes"] = double(r.stats.local_boxes);
  state.counters["leaves"] = double(r.stats.leaves);
  state.counters["parameter_cells"] = double(r.stats.parameter_cells);
  state.counters["parameter_boxes"] = double(cert.parameter_boxes);
  state.counters["threads"] = threads;
}

void BM_CheckCertificate(benchmark::State& state) {
  const double s = double(state.range(0)) / 1000.0;
  const int threads = int(state.range(1));
  const ServoCertificate cert = certify_box(s, threads);
  const std::string text = certificate_json(cert);
  CheckOptions opt;
  opt.threads = threads;
  CheckResult r;
  double seconds = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    r = check_certificate(text, opt);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  state.counters["width_fraction"] = s;
  state.counters["certified"] = cert.result.verdict == CertifyVerdict::kCertified ? 1 : 0;
  state.counters["passed"] = r.ok ? 1 : 0;
  state.counters["leaves"] = double(r.shell_leaves + r.local_leaves);
  state.counters["evaluations"] = double(r.evaluations);
  state.counters["vs_certify"] = seconds / cert.result.stats.seconds_total;
  state.counters["threads"] = threads;
}

// One evaluation of the interval loop (ServoIntervalModel::evaluate: f, validity and the
// Jacobian over a state box of 1 cm / 0.01 rad and +-0.01 parameter boxes, decoupled set, taught
// s*) and its baseline in the same run, the double-precision planar rate at one state
// (planar_closed_loop_rate): the ratio of their times is the cost of one interval box in double
// evaluations.
Scenario interval_scenario() {
  Scenario s;
  s.task.features = FeatureSetKind::kDecoupled;
  s.task.desired = DesiredSource::kTaught;
  s.task.initial_position = Eigen::Vector3d(0.0, 0.0, -0.7);
  s.controller.gain = 0.8;
  s.errors.fx_scale = 1.05;
  s.errors.fy_scale = 0.97;
  s.errors.u0_offset = 4.0;
  s.errors.v0_offset = -3.0;
  return s;
}

void BM_IntervalBoxEvaluation(benchmark::State& state) {
  const ServoIntervalModel model(interval_scenario(),
                                 {ServoParameter::kFxScale, ServoParameter::kFyScale,
                                  ServoParameter::kU0Offset, ServoParameter::kV0Offset});
  const Eigen::VectorXd p = model.nominal_parameters();
  IntervalVector X(3), P(4);
  long k = 0;
  for (auto _ : state) {
    const double d = 1e-3 * double(k++ % 100);
    X << Interval(0.05 + d, 0.06 + d), Interval(-0.03, -0.02), Interval(0.6, 0.61);
    for (int j = 0; j < 4; ++j) P(j) = Interval(p(j) - 0.01, p(j) + 0.01);
    benchmark::DoNotOptimize(model.evaluate(X, P));
  }
}

void BM_PlanarRateDouble(benchmark::State& state) {
  const ServoSystem sys = build_servo_system(interval_scenario());
  long k = 0;
  for (auto _ : state) {
    const double d = 1e-3 * double(k++ % 100);
    benchmark::DoNotOptimize(
        planar_closed_loop_rate<double>(sys, Eigen::Vector3d(0.055 + d, -0.025, 0.605)));
  }
}

BENCHMARK(BM_PlanarRateDouble)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IntervalBoxEvaluation)->Unit(benchmark::kMicrosecond);

// s = 0.0125 ... 1 (x 1000; s = 1 is the target) on one thread, then s = 0.5 and 1 on
// two threads (the same boxes).
BENCHMARK(BM_CertifyDecoupled)
    ->ArgsProduct({{12, 25, 50, 100, 200, 500, 1000}, {1}})
    ->ArgsProduct({{500, 1000}, {2}})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

// The checker: s = 0.2 and 0.5 on one thread, s = 0.5 and 1 (the target) on two.
BENCHMARK(BM_CheckCertificate)
    ->ArgsProduct({{200, 500}, {1}})
    ->ArgsProduct({{500, 1000}, {2}})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace
