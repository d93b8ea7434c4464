// Spot detection on rendered 640x480 frames (docs/images.md), one core (cv::setNumThreads(1)):
//   BM_Detect/full            SpotDetector::detect: noise estimate, tiled background, threshold,
//                             connected components, association to the lasers, Gaussian-fit
//                             sub-pixel positions (the default options).
//   BM_Detect/moments         the same with grey-weighted centroids instead of the fit.
//   BM_Detect/tracked         the same as full, with the previous frame's detection (tracking).
//   BM_SimpleBlobDetector     baseline: OpenCV's SimpleBlobDetector configured for bright blobs
//                             (blobColor = 255, thresholds 90..240 step 10, repeatability 1,
//                             area >= 1, no shape filters: the settings that find the most spots)
//                             on the same frames. It only finds blobs (no association, no
//                             background model).
//   BM_DetectVsSimpleBlob     both on the same frame in each iteration (manual time = ours);
//                             counter speedup = SimpleBlobDetector time / ours, same run.
//   BM_RenderFrame/n          the renderer (render.hpp), n x n rays per pixel, default options.
// Frames: 16 random poses of the default scenario (depth 0.5-1.2 m along the axis, tilt up to
// 30 deg, beam radius 1.2-1.8 mm, read noise 2 grey levels + shot noise), rendered untimed.
// Counters rms_px: error of the detected spots against the ground truth (SimpleBlobDetector: its
// nearest keypoint to each true spot); ok: fraction of spots found.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <opencv2/core/utility.hpp>
#include <opencv2/features2d.hpp>
#include <random>
#include <vector>

#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/vision/detect.hpp>
#include <slvs/vision/render.hpp>

namespace slvs::bench {
namespace {

struct Frames {
  ServoSystem system;
  std::vector<cv::Mat> images;
  std::vector<std::vector<Eigen::Vector2d>> truth;
};

Pose<double> looking_at(double depth, double tilt_deg, double azimuth,
                        const Eigen::Vector3d& target) {
  Pose<double> p;
  p.R = so3_exp<double>(Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0.0) * tilt_deg *
                        kDegToRad);
  p.p = target - depth * p.R.col(2);
  return p;
}

const Frames& frames() {
  static const Frames f = [] {
    Frames out{
        build_servo_system(parse_scenario(default_scenario_toml(), {}, "default.toml")), {}, {}};
    std::mt19937_64 rng(20240601);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    for (int i = 0; i < 16; ++i) {
      RenderOptions o;
      o.seed = 99;
      o.beam_radius = 1.2e-3 + 0.6e-3 * U(rng);
      const Pose<double> pose =
          looking_at(0.5 + 0.7 * U(rng), 30.0 * U(rng), 2 * kPi * U(rng),
                     Eigen::Vector3d(0.1 * (U(rng) - 0.5), 0.1 * (U(rng) - 0.5), 0.0));
      const RenderedFrame r = render_frame(out.system, pose, o, std::uint64_t(i));
      out.images.push_back(r.image);
      std::vector<Eigen::Vector2d> t;
      for (const auto& s : r.truth) t.push_back(s.pixel);
      out.truth.push_back(t);
    }
    return out;
  }();
  return f;
}

cv::Ptr<cv::SimpleBlobDetector> simple_blob_detector() {
  cv::SimpleBlobDetector::Params p;
  p.filterByColor = true;
  p.blobColor = 255;
  p.minThreshold = 90;
  p.maxThreshold = 240;
  p.thresholdStep = 10;
  p.minRepeatability = 1;
  p.minDistBetweenBlobs = 3;
  p.filterByArea = true;
  p.minArea = 1;
  p.maxArea = 600;
  p.filterByCircularity = false;
  p.filterByInertia = false;
  p.filterByConvexity = false;
  return cv::SimpleBlobDetector::create(p);
}

// Accuracy of our detector on every frame (untimed).
void accuracy(SpotDetector& detector, benchmark::State& state) {
  const Frames& f = frames();
  double se = 0.0;
  int ok = 0, n = 0;
  for (std::size_t i = 0; i < f.images.size(); ++i) {
    const DetectionResult d = detector.detect(f.images[i]);
    for (std::size_t k = 0; k < d.lasers.size(); ++k, ++n) {
      if (d.lasers[k].status != DetectionStatus::kOk) continue;
      se += (*d.lasers[k].pixel - f.truth[i][k]).squaredNorm();
      ++ok;
    }
  }
  if (ok < n) state.SkipWithError("a spot was not detected in a benchmark frame");
  state.counters["rms_px"] = ok ? std::sqrt(se / ok) : NAN;
  state.counters["ok"] = double(ok) / n;
}

void BM_Detect(benchmark::State& state, CentroidMethod method, bool tracked) {
  cv::setNumThreads(1);
  const Frames& f = frames();
  DetectorOptions o;
  o.centroid = method;
  SpotDetector detector(f.system.model_camera, f.system.model_sensor, o);
  std::vector<DetectionResult> previous;
  for (const auto& image : f.images) previous.push_back(detector.detect(image));
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t j = i++ % f.images.size();
    DetectionResult d = detector.detect(f.images[j], tracked ? &previous[j] : nullptr);
    benchmark::DoNotOptimize(d);
  }
  accuracy(detector, state);
  state.counters["frames_per_s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

std::pair<double, int> blob_accuracy(const std::vector<cv::KeyPoint>& kp,
                                     const std::vector<Eigen::Vector2d>& truth) {
  double se = 0.0;
  int found = 0;
  for (const auto& t : truth) {
    double best = 1e9;
    for (const auto& k : kp) {
      // OpenCV's pixel centres are integers: + 0.5 to our convention.
      best = std::min(best, (Eigen::Vector2d(k.pt.x + 0.5, k.pt.y + 0.5) - t).norm());
    }
    if (best < 3.0) se += best * best, ++found;
  }
  return {se, found};
}

void BM_SimpleBlobDetector(benchmark::State& state) {
  cv::setNumThreads(1);
  const Frames& f = frames();
  auto sbd = simple_blob_detector();
  std::vector<cv::KeyPoint> kp;
  std::size_t i = 0;
  for (auto _ : state) {
    sbd->detect(f.images[i++ % f.images.size()], kp);
    benchmark::DoNotOptimize(kp);
  }
  double se = 0.0;
  int found = 0, n = 0;
  for (std::size_t j = 0; j < f.images.size(); ++j) {
    sbd->detect(f.images[j], kp);
    const auto [s, c] = blob_accuracy(kp, f.truth[j]);
    se += s, found += c, n += int(f.truth[j].size());
  }
  state.counters["rms_px"] = found ? std::sqrt(se / found) : NAN;
  state.counters["ok"] = double(found) / n;
  state.counters["frames_per_s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_DetectVsSimpleBlob(benchmark::State& state) {
  cv::setNumThreads(1);
  const Frames& f = frames();
  SpotDetector detector(f.system.model_camera, f.system.model_sensor);
  auto sbd = simple_blob_detector();
  std::vector<cv::KeyPoint> kp;
  double ours = 0.0, theirs = 0.0;
  std::size_t i = 0;
  for (auto _ : state) {
    const cv::Mat& image = f.images[i++ % f.images.size()];
    const auto t0 = std::chrono::steady_clock::now();
    DetectionResult d = detector.detect(image);
    benchmark::DoNotOptimize(d);
    const auto t1 = std::chrono::steady_clock::now();
    sbd->detect(image, kp);
    benchmark::DoNotOptimize(kp);
    const auto t2 = std::chrono::steady_clock::now();
    const double a = std::chrono::duration<double>(t1 - t0).count();
    ours += a, theirs += std::chrono::duration<double>(t2 - t1).count();
    state.SetIterationTime(a);
  }
  const double n = double(std::max<std::int64_t>(1, state.iterations()));
  state.counters["ours_us"] = 1e6 * ours / n;
  state.counters["simpleblob_us"] = 1e6 * theirs / n;
  state.counters["speedup"] = ours > 0.0 ? theirs / ours : NAN;
}

void BM_RenderFrame(benchmark::State& state) {
  const Frames& f = frames();
  RenderOptions o;
  o.supersampling = int(state.range(0));
  const Renderer renderer(f.system.true_camera, o);
  const Pose<double> pose = pose_from_position_rotation_deg<double>(
      f.system.scenario.task.initial_position, f.system.scenario.task.initial_rotation_deg);
  std::uint64_t i = 0;
  for (auto _ : state) {
    RenderedFrame r = renderer.render(pose, f.system.surface_world, f.system.true_sensor, i++);
    benchmark::DoNotOptimize(r);
  }
}

BENCHMARK_CAPTURE(BM_Detect, full, CentroidMethod::kGaussianFit, false)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Detect, moments, CentroidMethod::kMoments, false)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Detect, tracked, CentroidMethod::kGaussianFit, true)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SimpleBlobDetector)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DetectVsSimpleBlob)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RenderFrame)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace slvs::bench
