// Decoding throughput of the coded structured-light patterns (coded/pattern.hpp), one core
// (cv::setNumThreads(1)), on the same synthetic capture for every kind: a 1024x768 projector
// seen by a 640x480 camera through a tilted plane (a homography, about 1.6 projector pixels per
// camera pixel), Gaussian blur sigma 0.7 px, reflectance 0.8, ambient 10 and Gaussian noise
// sigma 2 grey levels (seeded), captured untimed.
//   BM_Decode/<kind>            Pattern::decode on that kind's frames (default options, both
//                               axes), for every kind. Counters: pixels_per_s (camera pixels),
//                               decoded
//                               (fraction of the camera pixels decoded), vs_opencv (OpenCV
//                               baseline processor time / ours, both measured in this run).
//   BM_RenderGeometry, BM_RenderFrame   the pattern renderer (below).
//   BM_OpencvGrayCodeBaseline   baseline: OpenCV's GrayCodePattern on the opencv_gray frames:
//                               the shadow mask (|white - black| > 40, its computeShadowMasks
//                               rule, which is private) then getProjPixel at every lit pixel.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <ctime>
#include <map>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/structured_light/graycodepattern.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include <slvs/coded/pattern.hpp>
#include <slvs/coded/pattern_render.hpp>

namespace slvs::bench {
namespace {

const cv::Size kCamera(640, 480);

PatternOptions options() {
  PatternOptions o;
  o.width = 1024;
  o.height = 768;
  o.axes = CodedAxes::kBoth;
  return o;
}

std::vector<cv::Mat> capture(const std::vector<cv::Mat>& images) {
  // Camera point (pixel centres at c + 0.5) -> projector point; warpPerspective takes indices.
  const cv::Matx33d camera_to_projector(1.45, 0.06, 40.0, -0.04, 1.5, 30.0, 0.0002, 0.0001, 1.0);
  const cv::Matx33d shift(1, 0, 0.5, 0, 1, 0.5, 0, 0, 1);
  const cv::Matx33d map = shift.inv() * camera_to_projector * shift;
  cv::RNG rng(20261222);
  std::vector<cv::Mat> out;
  for (const cv::Mat& image : images) {
    cv::Mat warped;
    cv::warpPerspective(image, warped, map, kCamera, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                        cv::BORDER_CONSTANT, cv::Scalar::all(0));
    warped.convertTo(warped, CV_32FC(image.channels()), 0.8, 10.0);
    cv::GaussianBlur(warped, warped, cv::Size(0, 0), 0.7);
    cv::Mat noise(warped.size(), warped.type());
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 2.0);
    cv::Mat bytes;
    cv::Mat(warped + noise).convertTo(bytes, CV_8U);
    out.push_back(bytes);
  }
  return out;
}

const std::vector<cv::Mat>& frames_of(PatternKind kind) {
  static std::map<PatternKind, std::vector<cv::Mat>> cache;
  auto it = cache.find(kind);
  if (it == cache.end())
    it = cache.emplace(kind, capture(make_pattern(kind, options())->generate())).first;
  return it->second;
}

// OpenCV's decoding of every camera pixel: the shadow mask, then getProjPixel where lit.
int opencv_decode(const cv::structured_light::GrayCodePattern& opencv,
                  const std::vector<cv::Mat>& patterns, const cv::Mat& white,
                  const cv::Mat& black) {
  cv::Mat mask(white.size(), CV_8U);
  for (int y = 0; y < white.rows; ++y)
    for (int x = 0; x < white.cols; ++x)
      mask.at<uchar>(y, x) =
          std::abs(double(white.at<uchar>(y, x)) - double(black.at<uchar>(y, x))) > 40 ? 1 : 0;
  int decoded = 0;
  cv::Point q;
  for (int y = 0; y < white.rows; ++y)
    for (int x = 0; x < white.cols; ++x)
      if (mask.at<uchar>(y, x) && !opencv.getProjPixel(patterns, x, y, q)) ++decoded;
  return decoded;
}

struct Baseline {
  cv::Ptr<cv::structured_light::GrayCodePattern> opencv;
  std::vector<cv::Mat> patterns;
  cv::Mat white, black;
};

const Baseline& baseline() {
  static const Baseline b = [] {
    cv::structured_light::GrayCodePattern::Params params;
    params.width = options().width;
    params.height = options().height;
    Baseline out{cv::structured_light::GrayCodePattern::create(params), {}, {}, {}};
    const std::vector<cv::Mat>& f = frames_of(PatternKind::kOpencvGray);
    out.patterns.assign(f.begin(), f.end() - 2);
    out.white = f[f.size() - 2];
    out.black = f.back();
    return out;
  }();
  return b;
}

// Processor time of this process (s): the ratios do not depend on the machine's other load.
double cpu_seconds() {
  return double(std::clock()) / CLOCKS_PER_SEC;
}

// The baseline's processor time per decode (s), the best of three, measured once per run.
double baseline_seconds() {
  static const double seconds = [] {
    cv::setNumThreads(1);
    const Baseline& b = baseline();
    double best = 1e30;
    for (int i = 0; i < 3; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(opencv_decode(*b.opencv, b.patterns, b.white, b.black));
      best = std::min(best,
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return best;
  }();
  return seconds;
}

void BM_OpencvGrayCodeBaseline(benchmark::State& state) {
  cv::setNumThreads(1);
  const Baseline& b = baseline();
  int decoded = 0;
  for (auto _ : state) {
    decoded = opencv_decode(*b.opencv, b.patterns, b.white, b.black);
    benchmark::DoNotOptimize(decoded);
  }
  state.counters["pixels_per_s"] =
      benchmark::Counter(double(state.iterations()) * kCamera.area(), benchmark::Counter::kIsRate);
  state.counters["decoded"] = double(decoded) / kCamera.area();
}

void BM_Decode(benchmark::State& state, PatternKind kind) {
  cv::setNumThreads(1);
  const auto pattern = make_pattern(kind, options());
  const std::vector<cv::Mat>& frames = frames_of(kind);
  DecodedMap map;
  double seconds = 0.0;
  for (auto _ : state) {
    const double t0 = cpu_seconds();
    map = pattern->decode(frames);
    benchmark::DoNotOptimize(map);
    seconds += cpu_seconds() - t0;
  }
  const double n = double(std::max<benchmark::IterationCount>(1, state.iterations()));
  state.counters["pixels_per_s"] =
      benchmark::Counter(double(state.iterations()) * kCamera.area(), benchmark::Counter::kIsRate);
  state.counters["decoded"] = double(cv::countNonZero(map.confidence > 0.0)) / kCamera.area();
  state.counters["frames"] = double(frames.size());
  state.counters["vs_opencv"] = seconds > 0.0 ? baseline_seconds() / (seconds / n) : NAN;
}

// Rendering of projected patterns (coded/pattern_render.hpp): a 640 x 480 camera with radial
// distortion, a 1024 x 768 projector 0.2 m to its right aimed at a ball 1 m ahead, n = 2, default
// noise, a random colour pattern. BM_RenderGeometry: building the renderer (subsample hits,
// shadows, shading); BM_RenderFrame/0: one frame; /1: one frame with projector defocus 1.5 px
// and camera blur 0.8 px.
PatternScene render_scene() {
  PatternScene scene;
  scene.camera = {800.0, 800.0, 320.0, 240.0, -0.05, 0.0, 640, 480};
  scene.projector =
      aimed_projector<double>({1500.0, 1500.0, 512.0, 384.0, 0.0, 0.0, 1024, 768},
                              Eigen::Vector3d(0.2, 0.0, 0.0), Eigen::Vector3d(0.0, 0.0, 1.0));
  scene.surface_world = sphere<double>(Eigen::Vector3d(0.0, 0.0, 1.0), 0.3);
  return scene;
}

void BM_RenderGeometry(benchmark::State& state) {
  const PatternScene scene = render_scene();
  for (auto _ : state) {
    const PatternRenderer renderer(scene);
    benchmark::DoNotOptimize(renderer.truth().lit_pixels);
  }
}

void BM_RenderFrame(benchmark::State& state) {
  PatternRenderOptions o;
  if (state.range(0) == 1) o.projector_blur_sigma = 1.5, o.blur_sigma = 0.8;
  const PatternRenderer renderer(render_scene(), o);
  cv::Mat pattern(768, 1024, CV_8UC3);
  cv::randu(pattern, 0, 256);
  std::uint64_t frame = 0;
  for (auto _ : state) benchmark::DoNotOptimize(renderer.render(pattern, frame++));
  state.counters["lit_pixels"] = renderer.truth().lit_pixels;
}

// One BM_Decode per kind that make_pattern builds.
const bool registered = [] {
  benchmark::RegisterBenchmark("BM_OpencvGrayCodeBaseline", BM_OpencvGrayCodeBaseline)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_RenderGeometry", BM_RenderGeometry)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_RenderFrame", BM_RenderFrame)
      ->Arg(0)
      ->Arg(1)
      ->Unit(benchmark::kMillisecond);
  for (PatternKind kind : all_pattern_kinds())
    benchmark::RegisterBenchmark((std::string("BM_Decode/") + to_string(kind)).c_str(), BM_Decode,
                                 kind)
        ->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace
}  // namespace slvs::bench
