// Renderer (vision/render.hpp) and spot detector (vision/detect.hpp): physics and ground truth,
// detection accuracy over 1000 random frames, and every kind of bad frame (docs/images.md).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <ctime>
#include <opencv2/imgproc.hpp>
#include <random>

#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/vision/detect.hpp>
#include <slvs/vision/render.hpp>

#include "image_builders.hpp"

namespace slvs {
namespace {

using slvs::testing::paint_blob;

ServoSystem default_system(const std::vector<std::string>& overrides = {}) {
  return build_servo_system(parse_scenario(default_scenario_toml(), overrides, "default.toml"));
}

// Camera whose optical axis meets the plane z_w = 0 at `target`, `depth` away, tilted by
// `tilt_deg` about the horizontal axis at angle `azimuth`.
Pose<double> looking_at(double depth, double tilt_deg, double azimuth,
                        const Eigen::Vector3d& target = Eigen::Vector3d::Zero()) {
  Pose<double> p;
  p.R = so3_exp<double>(Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0.0) * tilt_deg *
                        kDegToRad);
  p.p = target - depth * p.R.col(2);
  return p;
}

// The default detector of the system's model camera and sensor, on one image.
DetectionResult detect(const ServoSystem& sys, const cv::Mat& image) {
  return SpotDetector(sys.model_camera, sys.model_sensor).detect(image);
}

// The default render options but the lasers' peak irradiance (0: no spots, 4: saturated ones).
RenderOptions with_laser_irradiance(double irradiance) {
  RenderOptions o;
  o.laser_irradiance = irradiance;
  return o;
}

RenderOptions noise_free() {
  RenderOptions o;
  o.read_noise = 0.0;
  o.electrons_per_grey = 0.0;
  return o;
}

// ---- Renderer ----

TEST(Render, DeterministicPerSeedAndFrame) {
  const ServoSystem sys = default_system();
  const Renderer r(sys.true_camera);
  const Pose<double> pose = looking_at(0.8, 10.0, 0.3);
  const cv::Mat a = r.render(pose, sys.surface_world, sys.true_sensor, 3).image;
  const cv::Mat b = r.render(pose, sys.surface_world, sys.true_sensor, 3).image;
  const cv::Mat c = r.render(pose, sys.surface_world, sys.true_sensor, 4).image;
  ASSERT_EQ(a.type(), CV_8UC1);
  EXPECT_EQ(a.cols, 640);
  EXPECT_EQ(a.rows, 480);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0.0);
  RenderOptions other;
  other.seed = 2;
  const cv::Mat d =
      Renderer(sys.true_camera, other).render(pose, sys.surface_world, sys.true_sensor, 3).image;
  EXPECT_GT(cv::norm(a, d, cv::NORM_L1), 0.0);
}

// Flat frame (no laser): mean = exposure * albedo * (ambient + light * cos), variance = read^2 +
// mean / electrons_per_grey; Gaussian tails (ziggurat) checked at 3 sigma.
TEST(Render, BackgroundAndNoiseStatistics) {
  const ServoSystem sys = default_system();
  RenderOptions o = with_laser_irradiance(0.0);
  o.read_noise = 3.0;
  o.electrons_per_grey = 10.0;
  const double tilt = 20.0;
  const RenderedFrame f =
      Renderer(sys.true_camera, o)
          .render(looking_at(0.7, tilt, 1.0), sys.surface_world, sys.true_sensor);
  const double mean = 255.0 * 0.6 * (0.2 + 0.3 * std::cos(tilt * kDegToRad));
  const double sigma = std::sqrt(9.0 + mean / 10.0);
  cv::Scalar m, s;
  cv::meanStdDev(f.image, m, s);
  EXPECT_NEAR(m[0], mean, 0.05);
  EXPECT_NEAR(s[0], std::sqrt(sigma * sigma + 1.0 / 12.0), 0.03 * sigma);  // + rounding
  // Tails: the rounded value leaves [lo, hi] when the continuous one leaves [lo - 1/2, hi + 1/2].
  const int lo = int(std::ceil(mean - 3.0 * sigma)), hi = int(std::floor(mean + 3.0 * sigma));
  int beyond = 0;
  for (int y = 0; y < f.image.rows; ++y)
    for (int x = 0; x < f.image.cols; ++x) {
      const int v = f.image.at<unsigned char>(y, x);
      beyond += v < lo || v > hi;
    }
  const double p = 0.5 * std::erfc((mean - (lo - 0.5)) / (sigma * std::sqrt(2.0))) +
                   0.5 * std::erfc((hi + 0.5 - mean) / (sigma * std::sqrt(2.0)));
  const double expected = p * double(f.image.total());
  EXPECT_NEAR(beyond, expected, 5.0 * std::sqrt(expected));
  EXPECT_NEAR(f.truth[0].background, mean, 1e-9);
}

// The truth is cast_spots with the true camera and the true sensor, errors included.
TEST(Render, TruthIsTheTrueSpotPixel) {
  const ServoSystem sys =
      default_system({"errors.u0_offset=12.0", "errors.fx_scale=1.03",
                      "errors.sensor_rotation_deg=[0.5,-0.3,0]", "camera.k1=-0.2"});
  const Pose<double> pose = looking_at(0.9, 15.0, 2.0, Eigen::Vector3d(0.02, -0.01, 0.0));
  const RenderedFrame f = render_frame(sys, pose);
  const auto spots =
      cast_spots(sys.true_sensor, pulled_back(sys.surface_world, pose), sys.true_camera);
  ASSERT_EQ(f.truth.size(), spots.size());
  for (std::size_t k = 0; k < spots.size(); ++k) {
    EXPECT_EQ(f.truth[k].status, spots[k].status);
    EXPECT_TRUE(f.truth[k].visible);
    EXPECT_LT((f.truth[k].pixel - spots[k].pixel).norm(), 1e-12);
    EXPECT_NEAR(f.truth[k].depth, spots[k].P.z(), 1e-12);
  }
}

// Footprint: fronto-parallel, the image covariance is (f w / (2 Z))^2 I (w the 1/e^2 radius). A
// laser inclined by theta on a fronto-parallel plane: elongated by exactly 1/cos(theta) along the
// incidence direction, peak lowered by cos(theta). Lasers parallel to the optical axis on a tilted
// plane: the oblique view foreshortens the footprint by about the same cos, so it stays round.
TEST(Render, FootprintFromBeamRadiusAndIncidence) {
  const ServoSystem sys = default_system();
  RenderOptions o = noise_free();
  o.beam_radius = 2e-3;
  const Renderer r(sys.true_camera, o);
  const auto flat = r.truth(looking_at(0.8, 0.0, 0.0), sys.surface_world, sys.true_sensor);
  const double s = 800.0 * 1e-3 / 0.8;
  for (const auto& t : flat) {
    EXPECT_NEAR(t.covariance(0, 0), s * s, 1e-9);
    EXPECT_NEAR(t.covariance(1, 1), s * s, 1e-9);
    EXPECT_NEAR(t.covariance(0, 1), 0.0, 1e-12);
    EXPECT_NEAR(t.incidence_deg, 0.0, 1e-9);
    EXPECT_NEAR(t.peak, 255.0 * 0.6, 1e-9);
  }
  const double theta = 40.0 * kDegToRad;
  const LaserSensor<double> inclined = {
      {Eigen::Vector3d(-0.8 * std::tan(theta), 0.0, 0.0),
       Eigen::Vector3d(std::sin(theta), 0.0, std::cos(theta))}};  // meets the axis at Z = 0.8
  const auto t = r.truth(looking_at(0.8, 0.0, 0.0), sys.surface_world, inclined)[0];
  EXPECT_NEAR(t.pixel.x(), 320.0, 1e-9);
  EXPECT_NEAR(t.incidence_deg, 40.0, 1e-9);
  EXPECT_NEAR(t.covariance(0, 0), std::pow(s / std::cos(theta), 2), 1e-9);
  EXPECT_NEAR(t.covariance(1, 1), s * s, 1e-9);
  EXPECT_NEAR(t.peak, 255.0 * 0.6 * std::cos(theta), 1e-9);
  const auto tilted = r.truth(looking_at(0.8, 40.0, 0.0), sys.surface_world, sys.true_sensor);
  for (const auto& q : tilted) {
    EXPECT_NEAR(q.incidence_deg, 40.0, 1e-6);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(q.covariance);
    EXPECT_LT(std::sqrt(eig.eigenvalues()(1) / eig.eigenvalues()(0)), 1.15);
    EXPECT_NEAR(q.peak, 255.0 * 0.6 * std::cos(theta), 1e-9);
  }
  // Blur adds to the covariance and lowers the peak accordingly.
  o.blur_sigma = 0.7;
  const auto blurred = Renderer(sys.true_camera, o)
                           .truth(looking_at(0.8, 0.0, 0.0), sys.surface_world, sys.true_sensor);
  EXPECT_NEAR(blurred[0].covariance(0, 0), s * s + 0.49, 1e-9);
  EXPECT_NEAR(blurred[0].peak, 255.0 * 0.6 * s * s / (s * s + 0.49), 1e-9);
}

// Noise-free frames: the detected spot is the true centre (no model bias), for the image
// Gaussian and the exact beam profile, with and without lens distortion.
TEST(Render, NoiseFreeSpotsAreCentredOnTheTruth) {
  for (int variant = 0; variant < 3; ++variant) {
    const ServoSystem sys =
        default_system(variant == 2 ? std::vector<std::string>{"camera.k1=-0.25", "camera.k2=0.05"}
                                    : std::vector<std::string>{});
    RenderOptions o = noise_free();
    o.supersampling = 4;
    if (variant == 1) o.spot_shape = SpotShape::kBeamProfile;
    const Renderer r(sys.true_camera, o);
    SpotDetector det(sys.model_camera, sys.model_sensor);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    double se = 0.0;
    Eigen::Vector2d bias = Eigen::Vector2d::Zero();
    int n = 0;
    for (int i = 0; i < 40; ++i) {
      const RenderedFrame f = r.render(looking_at(0.5 + 0.7 * U(rng), 35.0 * U(rng), 6.28 * U(rng)),
                                       sys.surface_world, sys.true_sensor, i);
      const DetectionResult d = det.detect(f.image);
      for (std::size_t k = 0; k < 4; ++k) {
        ASSERT_EQ(d.lasers[k].status, DetectionStatus::kOk) << d.failure();
        const Eigen::Vector2d e = *d.lasers[k].pixel - f.truth[k].pixel;
        se += e.squaredNorm(), bias += e, ++n;
      }
    }
    // Only the 8-bit quantisation remains.
    EXPECT_LT(std::sqrt(se / n), 0.01) << "variant " << variant;
    EXPECT_LT((bias / n).norm(), 0.002) << "variant " << variant;
  }
}

TEST(Render, SphereAndOcclusion) {
  // A sphere seen from outside: spots visible; its shading varies (Lambertian).
  const ServoSystem sys = build_servo_system(
      load_scenario_file(std::string(SLVS_SOURCE_DIR) + "/scenarios/sphere_points.toml"));
  const Pose<double> start = pose_from_position_rotation_deg<double>(
      sys.scenario.task.initial_position, sys.scenario.task.initial_rotation_deg);
  const RenderedFrame f = render_frame(sys, start);
  const DetectionResult d = detect(sys, f.image);
  for (std::size_t k = 0; k < 4; ++k) {
    ASSERT_TRUE(f.truth[k].visible);
    ASSERT_EQ(d.lasers[k].status, DetectionStatus::kOk) << d.failure();
    EXPECT_LT((*d.lasers[k].pixel - f.truth[k].pixel).norm(), 0.15);
  }
  // Occlusion: a laser whose spot lies on the far side of a small sphere is hidden by its front.
  const Surface<double> ball = sphere<double>(Eigen::Vector3d(0.0, 0.0, 1.0), 0.2);
  LaserSensor<double> sensor = {{Eigen::Vector3d(0.0, 0.0, 2.0), Eigen::Vector3d(0, 0, -1)}};
  const auto truth = Renderer(sys.true_camera).truth(Pose<double>{}, ball, sensor);
  EXPECT_TRUE(truth[0].occluded);
  EXPECT_FALSE(truth[0].visible);
  EXPECT_FALSE(truth[0].drawn);
}

TEST(Render, BadOptionsThrow) {
  const ServoSystem sys = default_system();
  RenderOptions o;
  o.supersampling = 0;
  EXPECT_THROW(Renderer(sys.true_camera, o), std::invalid_argument);
  o = {};
  o.beam_radius = -1.0;
  EXPECT_THROW(Renderer(sys.true_camera, o), std::invalid_argument);
  o = {};
  o.read_noise = std::nan("");
  EXPECT_THROW(Renderer(sys.true_camera, o), std::invalid_argument);
  o = {};
  o.albedo = 1.5;
  EXPECT_THROW(Renderer(sys.true_camera, o), std::invalid_argument);
}

// ---- Detector ----

// The requirement: at read noise sigma = 2 grey levels (plus shot noise), the RMS spot error is
// under 0.05 px over 1000 random full frames: depth 0.45-1.2 m along the axis, tilt 0-35 deg in
// any direction, target up to 5 cm off the origin, beam radius 1.2-1.8 mm, both spot models.
// Only spots at least 10 px inside the image count (nearer ones are cut by the border).
TEST(Detect, RmsErrorOver1000RandomFramesAtNoise2) {
  const ServoSystem sys = default_system();
  SpotDetector det(sys.model_camera, sys.model_sensor);
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  double se = 0.0, worst = 0.0;
  Eigen::Vector2d bias = Eigen::Vector2d::Zero();
  int n = 0, not_ok = 0;
  for (int i = 0; i < 1000; ++i) {
    RenderOptions o;
    o.read_noise = 2.0;
    o.seed = 77;
    o.beam_radius = 1.2e-3 + 0.6e-3 * U(rng);
    o.spot_shape = i % 2 ? SpotShape::kBeamProfile : SpotShape::kImageGaussian;
    const Pose<double> pose =
        looking_at(0.45 + 0.75 * U(rng), 35.0 * U(rng), 2 * kPi * U(rng),
                   Eigen::Vector3d(0.1 * (U(rng) - 0.5), 0.1 * (U(rng) - 0.5), 0.0));
    const RenderedFrame f = Renderer(sys.true_camera, o)
                                .render(pose, sys.surface_world, sys.true_sensor, std::uint64_t(i));
    const DetectionResult d = det.detect(f.image);
    for (std::size_t k = 0; k < 4; ++k) {
      if (!f.truth[k].visible || f.truth[k].border_margin < 10.0) continue;
      if (d.lasers[k].status != DetectionStatus::kOk) {
        ++not_ok;
        ADD_FAILURE() << "frame " << i << ": " << d.failure();
        continue;
      }
      const Eigen::Vector2d e = *d.lasers[k].pixel - f.truth[k].pixel;
      se += e.squaredNorm(), bias += e, ++n;
      worst = std::max(worst, e.norm());
    }
  }
  const double rms = std::sqrt(se / n);
  EXPECT_GT(n, 3900);
  EXPECT_EQ(not_ok, 0);
  EXPECT_LT(rms, 0.05);
  EXPECT_LT((bias / n).norm(), 0.005);
  EXPECT_LT(worst, 0.3);
  RecordProperty("rms_px", std::to_string(rms));
  RecordProperty("max_px", std::to_string(worst));
  std::printf("[ info ] %d spots: rms %.4f px, bias (%.4f, %.4f) px, max %.3f px\n", n, rms,
              bias.x() / n, bias.y() / n, worst);
}

// The grey-weighted centroid (the simple estimator) is unbiased but noise-limited.
TEST(Detect, MomentsCentroidIsUnbiasedButNoisier) {
  const ServoSystem sys = default_system();
  DetectorOptions dop;
  dop.centroid = CentroidMethod::kMoments;
  SpotDetector moments(sys.model_camera, sys.model_sensor, dop);
  SpotDetector fit(sys.model_camera, sys.model_sensor);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  double se_m = 0.0, se_f = 0.0;
  Eigen::Vector2d bias = Eigen::Vector2d::Zero();
  int n = 0;
  const Renderer r(sys.true_camera);
  for (int i = 0; i < 100; ++i) {
    const RenderedFrame f = r.render(looking_at(0.5 + 0.6 * U(rng), 30.0 * U(rng), 6.28 * U(rng)),
                                     sys.surface_world, sys.true_sensor, i);
    const DetectionResult a = moments.detect(f.image), b = fit.detect(f.image);
    for (std::size_t k = 0; k < 4; ++k) {
      ASSERT_EQ(a.lasers[k].status, DetectionStatus::kOk);
      const Eigen::Vector2d e = *a.lasers[k].pixel - f.truth[k].pixel;
      se_m += e.squaredNorm(), bias += e;
      se_f += (*b.lasers[k].pixel - f.truth[k].pixel).squaredNorm();
      ++n;
    }
  }
  EXPECT_LT((bias / n).norm(), 0.03);
  EXPECT_GT(std::sqrt(se_m / n), 2.0 * std::sqrt(se_f / n));
}

TEST(Detect, EpipolarSegmentsContainThePerfectSpots) {
  const ServoSystem sys = default_system({"camera.k1=-0.2"});
  const auto segments = epipolar_segments(sys.model_camera, sys.model_sensor, 0.15, 3.0);
  for (double depth : {0.3, 0.6, 1.0, 2.0})
    for (double tilt : {0.0, 20.0}) {
      const auto spots =
          cast_spots(sys.true_sensor, pulled_back(sys.surface_world, looking_at(depth, tilt, 0.7)),
                     sys.true_camera);
      for (std::size_t k = 0; k < spots.size(); ++k)
        EXPECT_LT(segments[k].distance(spots[k].pixel), 0.05) << depth << " " << tilt;
    }
}

TEST(Detect, FrameWithoutSpotsReportsEveryLaserMissing) {
  const ServoSystem sys = default_system();
  const RenderedFrame f = render_frame(sys, looking_at(0.7, 10.0, 0.0), with_laser_irradiance(0.0));
  const DetectionResult d = detect(sys, f.image);
  for (const auto& l : d.lasers) {
    EXPECT_EQ(l.status, DetectionStatus::kMissing);
    EXPECT_FALSE(l.pixel.has_value());
  }
  EXPECT_TRUE(d.rejected.empty());
  EXPECT_FALSE(d.usable());
  EXPECT_EQ(d.failure().rfind("laser 1 missing: no blob within 20 px", 0), 0u) << d.failure();
  EXPECT_NEAR(d.noise_sigma, std::sqrt(4.0 + 70.0 / 40.0), 0.3);
}

// Fronto-parallel at Z = 80 / 319 m: spots 1 and 3 sit about 1 px from the left and right borders.
TEST(Detect, SpotCutByTheBorder) {
  const ServoSystem sys = default_system();
  const double Z = 80.0 / 319.0;
  const RenderedFrame f = render_frame(sys, looking_at(Z, 0.0, 0.0));
  ASSERT_TRUE(f.truth[0].visible);
  ASSERT_NEAR(f.truth[0].pixel.x(), 639.0, 1e-9);
  const DetectionResult d = detect(sys, f.image);
  EXPECT_EQ(d.lasers[0].status, DetectionStatus::kCutByBorder) << d.failure();
  EXPECT_EQ(d.lasers[2].status, DetectionStatus::kCutByBorder);
  EXPECT_TRUE(d.lasers[0].pixel.has_value());
  EXPECT_EQ(d.lasers[1].status, DetectionStatus::kMissing);  // outside the image
  EXPECT_EQ(d.lasers[3].status, DetectionStatus::kMissing);
  EXPECT_NE(d.failure().find("touches the image border"), std::string::npos) << d.failure();
}

TEST(Detect, SaturatedSpot) {
  const ServoSystem sys = default_system();
  const RenderedFrame f = render_frame(sys, looking_at(0.6, 5.0, 0.0), with_laser_irradiance(4.0));
  const DetectionResult d = detect(sys, f.image);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(d.lasers[k].status, DetectionStatus::kSaturated);
    ASSERT_TRUE(d.lasers[k].pixel.has_value());
    EXPECT_GT(d.lasers[k].blob->saturated_pixels, 0);
    // The fit leaves the clipped pixels out: still close to the truth.
    EXPECT_LT((*d.lasers[k].pixel - f.truth[k].pixel).norm(), 0.2);
  }
  EXPECT_FALSE(d.usable());
  EXPECT_TRUE(d.usable(/*accept_saturated=*/true));
  EXPECT_EQ(d.failure().rfind("laser 1 saturated", 0), 0u) << d.failure();
}

TEST(Detect, StrayBlobOffTheEpipolarLinesIsRejected) {
  const ServoSystem sys = default_system();
  RenderedFrame f = render_frame(sys, looking_at(0.7, 10.0, 0.4));
  const Eigen::Vector2d stray(500.0, 400.0);  // far from every segment (the cross's diagonals)
  paint_blob(f.image, stray, 1.2, 150.0);
  const DetectionResult d = detect(sys, f.image);
  EXPECT_TRUE(d.usable()) << d.failure();
  ASSERT_EQ(d.rejected.size(), 1u);
  EXPECT_EQ(d.rejected[0].reason, BlobRejection::kOffEpipolar);
  EXPECT_LT((d.rejected[0].blob.centroid - stray).norm(), 0.5);
  for (std::size_t k = 0; k < 4; ++k)
    EXPECT_LT((*d.lasers[k].pixel - f.truth[k].pixel).norm(), 0.2);
}

// A stray blob on laser 2's epipolar line: the detector cannot tell which is the spot.
TEST(Detect, StrayBlobOnAnEpipolarLineMakesTheLaserAmbiguous) {
  const ServoSystem sys = default_system();
  RenderedFrame f = render_frame(sys, looking_at(0.7, 10.0, 0.4));
  const Eigen::Vector2d stray = f.truth[1].pixel + Eigen::Vector2d(1.0, 40.0);
  paint_blob(f.image, stray, 1.0, 150.0);
  SpotDetector det(sys.model_camera, sys.model_sensor);
  const DetectionResult d = det.detect(f.image);
  EXPECT_EQ(d.lasers[1].status, DetectionStatus::kAmbiguous);
  EXPECT_FALSE(d.lasers[1].pixel.has_value());
  EXPECT_EQ(d.lasers[1].candidates, 2);
  for (std::size_t k : {0, 2, 3}) EXPECT_EQ(d.lasers[k].status, DetectionStatus::kOk);
  ASSERT_EQ(d.rejected.size(), 2u);
  for (const auto& r : d.rejected) EXPECT_EQ(r.reason, BlobRejection::kAmbiguous);
  EXPECT_EQ(d.failure().rfind("laser 2 ambiguous: 2 blobs within 20 px", 0), 0u) << d.failure();
  // With tracking from a clean previous frame, the stray is outside laser 2's window (25 px).
  const DetectionResult clean = det.detect(render_frame(sys, looking_at(0.7, 10.0, 0.4)).image);
  ASSERT_TRUE(clean.usable());
  const DetectionResult tracked = det.detect(f.image, &clean);
  EXPECT_TRUE(tracked.tracked);
  EXPECT_TRUE(tracked.usable()) << tracked.failure();
  ASSERT_EQ(tracked.rejected.size(), 1u);
  EXPECT_EQ(tracked.rejected[0].reason, BlobRejection::kOutsideTrack);
}

// One blob that could be either of two lasers (both within the gate), the other spot missing.
TEST(Detect, BlobSharedByTwoLasersIsAmbiguous) {
  const ServoSystem sys = default_system();
  cv::Mat image(480, 640, CV_8UC1, cv::Scalar(70));
  paint_blob(image, Eigen::Vector2d(345.0, 265.0), 1.0, 150.0);  // between the +x and +y lines
  DetectorOptions o;
  o.gate = 30.0;  // the blob is 25 px from both segments
  SpotDetector det(sys.model_camera, sys.model_sensor, o);
  const DetectionResult d = det.detect(image);
  EXPECT_EQ(d.lasers[0].status, DetectionStatus::kAmbiguous);
  EXPECT_EQ(d.lasers[1].status, DetectionStatus::kAmbiguous);
  EXPECT_EQ(d.lasers[2].status, DetectionStatus::kMissing);
  EXPECT_EQ(d.lasers[3].status, DetectionStatus::kMissing);
}

// A bright disc much larger than a spot on laser 1's line: the opening keeps it as background, only
// single-pixel rim fragments remain in the top-hat and they are too small to be spots.
TEST(Detect, LargeBrightObjectIsBackground) {
  const ServoSystem sys = default_system();
  RenderedFrame f = render_frame(sys, looking_at(0.7, 10.0, 0.4));
  cv::circle(f.image, cv::Point(560, 240), 20, cv::Scalar(250), -1);
  const DetectionResult d = detect(sys, f.image);
  EXPECT_TRUE(d.usable()) << d.failure();
  for (const auto& r : d.rejected) {
    EXPECT_EQ(r.reason, BlobRejection::kTooSmall);
    EXPECT_EQ(r.blob.area, 1);
  }
  for (std::size_t k = 0; k < 4; ++k)
    EXPECT_LT((*d.lasers[k].pixel - f.truth[k].pixel).norm(), 0.2);
}

// The true sensor misaligned by 2 deg (misaligned_robust.toml): spots 28-42 px off the nominal
// lines: missing with the default 20 px gate, found with a 50 px gate.
TEST(Detect, MisalignedSensorNeedsAWiderGate) {
  const ServoSystem sys = build_servo_system(
      load_scenario_file(std::string(SLVS_SOURCE_DIR) + "/scenarios/misaligned_robust.toml"));
  const RenderedFrame f0 = render_frame(sys, sys.desired_pose);
  EXPECT_EQ(detect(sys, f0.image).lasers[0].status, DetectionStatus::kMissing);
  DetectorOptions wide;
  wide.gate = 50.0;
  SpotDetector det(sys.model_camera, sys.model_sensor, wide);
  for (const Pose<double>& pose :
       {pose_from_position_rotation_deg<double>(sys.scenario.task.initial_position,
                                                sys.scenario.task.initial_rotation_deg),
        sys.desired_pose}) {
    const RenderedFrame f = render_frame(sys, pose);
    const DetectionResult d = det.detect(f.image);
    for (std::size_t k = 0; k < 4; ++k) {
      ASSERT_EQ(d.lasers[k].status, DetectionStatus::kOk) << d.failure();
      EXPECT_GT(d.lasers[k].epipolar_distance, 20.0);
      EXPECT_LT((*d.lasers[k].pixel - f.truth[k].pixel).norm(), 0.2);
    }
  }
}

TEST(Detect, BadInputThrows) {
  const ServoSystem sys = default_system();
  SpotDetector det(sys.model_camera, sys.model_sensor);
  EXPECT_THROW(det.detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(det.detect(cv::Mat(240, 320, CV_8UC1, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(det.detect(cv::Mat()), std::invalid_argument);
  DetectorOptions o;
  o.gate = 0.0;
  EXPECT_THROW(SpotDetector(sys.model_camera, sys.model_sensor, o), std::invalid_argument);
  o = {};
  o.mu_max = o.mu_min;
  EXPECT_THROW(SpotDetector(sys.model_camera, sys.model_sensor, o), std::invalid_argument);
  EXPECT_THROW(SpotDetector(sys.model_camera, {}, {}), std::invalid_argument);
}

TEST(Detect, DrawDetections) {
  const ServoSystem sys = default_system();
  const RenderedFrame f = render_frame(sys, looking_at(0.7, 10.0, 0.4));
  SpotDetector det(sys.model_camera, sys.model_sensor);
  const DetectionResult d = det.detect(f.image);
  std::vector<Eigen::Vector2d> truth;
  for (const auto& t : f.truth) truth.push_back(t.pixel);
  const cv::Mat out = draw_detections(f.image, det.segments(), d, &truth, 2);
  EXPECT_EQ(out.type(), CV_8UC3);
  EXPECT_EQ(out.cols, 1280);
  EXPECT_EQ(out.rows, 960);
}

}  // namespace
}  // namespace slvs
