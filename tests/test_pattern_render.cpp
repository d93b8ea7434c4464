// Renderer of projected patterns (coded/pattern_render.hpp): ground truth consistency, a column
// ramp decoded back to u_p, shading, shadows, colour (reflectance, crosstalk, luminance, texture),
// projector response and defocus, noise and determinism, bad options and scenes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include <slvs/coded/pattern_render.hpp>

#include "coded_builders.hpp"

namespace slvs {
namespace {

using slvs::testing::invalid_argument_of;

PinholeCamera<double> small_camera(double k1 = 0.0) {
  return {300.0, 300.0, 128.0, 64.0, k1, 0.0, 256, 128};
}

Projector<double> default_projector(double k1 = 0.0) {
  return aimed_projector({280.0, 280.0, 128.0, 64.0, k1, 0.0, 256, 128},
                         Eigen::Vector3d(0.2, 0.05, 0.0), Eigen::Vector3d(0.0, 0.0, 1.0));
}

// The surface is given in the camera frame and stored in the world.
PatternScene scene_with(const Surface<double>& surface_c,
                        const PinholeCamera<double>& camera = small_camera(),
                        const Projector<double>& projector = default_projector()) {
  PatternScene s;
  s.camera = camera;
  s.projector = projector;
  s.world_from_camera = pose_from_position_rotation_deg<double>(Eigen::Vector3d(0.1, -0.05, 0.3),
                                                                Eigen::Vector3d(5.0, -8.0, 20.0));
  s.surface_world = pulled_back(surface_c, s.world_from_camera.inverse());
  return s;
}

Surface<double> tilted_plane() {
  return plane_through<double>(Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d(0.1, -0.2, -1.0));
}
const Eigen::Vector3d kBallCentre(0.0, 0.0, 1.0);
Surface<double> ball() {
  return sphere<double>(kBallCentre, 0.25);
}
Surface<double> upright_cylinder() {
  return elliptic_cylinder<double>(Eigen::Vector3d(0.02, 0, 1.0), Eigen::Vector3d::UnitY(),
                                   Eigen::Vector3d::UnitX(), 0.2, 0.2);
}

// Exact radiometry: no noise, no ambient, no shading, white reflectance, one ray per pixel.
PatternRenderOptions exact(int supersampling = 1) {
  PatternRenderOptions o;
  o.supersampling = supersampling;
  o.reflectance = Eigen::Vector3d::Ones();
  o.cosine_shading = false;
  o.reference_distance = 0.0;
  o.ambient = Eigen::Vector3d::Zero();
  o.read_noise = 0.0;
  o.electrons_per_grey = 0.0;
  return o;
}

cv::Mat uniform_pattern(int type, const cv::Scalar& value) {
  return cv::Mat(128, 256, type, value);
}

cv::Mat column_ramp() {
  cv::Mat p(128, 256, CV_8UC1);
  for (int j = 0; j < p.rows; ++j)
    for (int i = 0; i < p.cols; ++i) p.at<std::uint8_t>(j, i) = std::uint8_t(i);
  return p;
}

PixelLight light_at(const PatternTruth& t, int j, int i) {
  return PixelLight(t.light.at<std::uint8_t>(j, i));
}

// The pixel and its 8 neighbours are all lit (every subsample of the pixel is lit).
bool lit_inside(const PatternTruth& t, int j, int i) {
  if (j < 1 || i < 1 || j + 1 >= t.light.rows || i + 1 >= t.light.cols) return false;
  for (int b = -1; b <= 1; ++b)
    for (int a = -1; a <= 1; ++a)
      if (light_at(t, j + b, i + a) != PixelLight::kLit) return false;
  return true;
}

// ---- Ground truth ----

TEST(PatternRender, TruthReprojectsOntoCameraProjectorAndSurface) {
  for (const Surface<double>& surface : {tilted_plane(), ball(), upright_cylinder()}) {
    const PatternScene scene = scene_with(surface, small_camera(-0.05));
    const PatternRenderer renderer(scene, exact());
    const PatternTruth& t = renderer.truth();
    const Surface<double> surface_c = pulled_back(scene.surface_world, scene.world_from_camera);
    ASSERT_GT(t.lit_pixels, 1000);
    double worst_projector = 0.0, worst_camera = 0.0, worst_surface = 0.0;
    int lit = 0;
    for (int j = 0; j < t.u.rows; ++j)
      for (int i = 0; i < t.u.cols; ++i) {
        const cv::Vec3d p = t.point.at<cv::Vec3d>(j, i);
        const Eigen::Vector3d P(p[0], p[1], p[2]);
        const PixelLight light = light_at(t, j, i);
        EXPECT_EQ(std::isnan(t.u.at<double>(j, i)), light != PixelLight::kLit);
        EXPECT_EQ(std::isnan(p[0]), light == PixelLight::kBackground);
        if (light == PixelLight::kBackground) continue;
        worst_camera = std::max(worst_camera,
                                (scene.camera.pixel(Eigen::Vector2d(P.x() / P.z(), P.y() / P.z())) -
                                 Eigen::Vector2d(i + 0.5, j + 0.5))
                                    .norm());
        worst_surface =
            std::max(worst_surface,
                     std::abs(std::visit([&](const auto& s) { return s.value(P); }, surface_c)));
        if (light != PixelLight::kLit) continue;
        ++lit;
        const Eigen::Vector2d uv(t.u.at<double>(j, i), t.v.at<double>(j, i));
        worst_projector = std::max(worst_projector, (scene.projector.project(P) - uv).norm());
        EXPECT_TRUE(scene.projector.in_image(uv));
      }
    EXPECT_EQ(lit, t.lit_pixels);
    EXPECT_LT(worst_projector, 1e-9);
    EXPECT_LT(worst_camera, 1e-9);
    EXPECT_LT(worst_surface, 1e-9);
  }
}

TEST(PatternRender, ShadingIsCosineTimesInverseSquare) {
  const PatternScene scene = scene_with(tilted_plane());
  PatternRenderOptions o = exact();
  o.cosine_shading = true;
  o.reference_distance = 0.9;
  const PatternRenderer renderer(scene, o);
  const PatternTruth& t = renderer.truth();
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.2, -1.0).normalized();  // faces the camera
  const cv::Mat frame = renderer.render(uniform_pattern(CV_8UC1, cv::Scalar(200)));
  double worst_shading = 0.0, worst_grey = 0.0;
  for (int j = 0; j < t.u.rows; ++j)
    for (int i = 0; i < t.u.cols; ++i) {
      if (light_at(t, j, i) != PixelLight::kLit) continue;
      const cv::Vec3d p = t.point.at<cv::Vec3d>(j, i);
      const Eigen::Vector3d l = scene.projector.centre() - Eigen::Vector3d(p[0], p[1], p[2]);
      const double expected = n.dot(l.normalized()) * std::pow(0.9 / l.norm(), 2);
      worst_shading = std::max(worst_shading, std::abs(t.shading.at<double>(j, i) - expected));
      // Grey camera of a grey pattern: luminance of (v, v, v) is v.
      const cv::Vec3b bgr = frame.at<cv::Vec3b>(j, i);
      for (int ch = 0; ch < 3; ++ch)
        worst_grey = std::max(worst_grey, std::abs(bgr[ch] - 200.0 * expected));
    }
  EXPECT_LT(worst_shading, 1e-12);
  EXPECT_LE(worst_grey, 0.5 + 1e-3);  // rounding to 8 bits
}

// ---- Decoding a ramp ----

TEST(PatternRender, ColumnRampDecodesBackToTrueColumn) {
  const PatternScene scene = scene_with(tilted_plane(), small_camera(-0.05));
  for (const int n : {1, 2}) {
    PatternRenderOptions o = exact(n);
    o.colour_camera = false;
    const PatternRenderer renderer(scene, o);
    const PatternTruth& t = renderer.truth();
    const cv::Mat frame = renderer.render(column_ramp());
    ASSERT_EQ(frame.type(), CV_8UC1);
    // Pattern value c = column: bilinear between column centres gives c = u_p - 0.5, so
    // u_p ~ grey + 0.5, within the 8-bit rounding (0.5 px); n = 2 averages 4 rays of a nearly
    // affine map (the projective part adds < 0.05 px here).
    double worst = 0.0, sum = 0.0;
    int count = 0;
    for (int j = 0; j < t.u.rows; ++j)
      for (int i = 0; i < t.u.cols; ++i) {
        if (!lit_inside(t, j, i)) continue;
        const double u = t.u.at<double>(j, i);
        if (u < 1.0 || u > 255.0) continue;  // the edge columns are clamped
        const double error = frame.at<std::uint8_t>(j, i) + 0.5 - u;
        worst = std::max(worst, std::abs(error));
        sum += error;
        ++count;
      }
    ASSERT_GT(count, 5000);
    EXPECT_LE(worst, n == 1 ? 0.5 + 1e-4 : 0.55) << "n = " << n;
    EXPECT_LT(std::abs(sum / count), 0.05) << "n = " << n;  // no bias: rounding averages out
  }
}

TEST(PatternRender, RampOfAnotherProjectorPoseDoesNotDecode) {
  // The decoding check can fail: the truth of one scene against the frame of a moved projector.
  const PatternScene scene = scene_with(tilted_plane());
  PatternScene moved = scene;
  moved.projector.camera_from_projector.p.x() += 0.01;
  PatternRenderOptions o = exact();
  o.colour_camera = false;
  const PatternRenderer renderer(scene, o);
  const cv::Mat frame = PatternRenderer(moved, o).render(column_ramp());
  const PatternTruth& t = renderer.truth();
  double worst = 0.0;
  for (int j = 0; j < t.u.rows; ++j)
    for (int i = 0; i < t.u.cols; ++i)
      if (lit_inside(t, j, i) && t.u.at<double>(j, i) > 20 && t.u.at<double>(j, i) < 230)
        worst =
            std::max(worst, std::abs(frame.at<std::uint8_t>(j, i) + 0.5 - t.u.at<double>(j, i)));
  EXPECT_GT(worst, 1.0);
}

// ---- Shadows ----

TEST(PatternRender, ShadowsWhereTheSurfaceFacesAwayFromTheProjector) {
  struct Case {
    const char* name;
    Surface<double> surface;
    Eigen::Vector3d axis;  // the normal is the component of P - centre across this (0: sphere)
    Eigen::Vector3d centre;
  };
  const Case cases[] = {
      {"sphere", ball(), Eigen::Vector3d::Zero(), kBallCentre},
      {"cylinder", upright_cylinder(), Eigen::Vector3d::UnitY(), Eigen::Vector3d(0.02, 0, 1.0)}};
  for (const Case& c : cases) {
    const PatternScene scene = scene_with(c.surface);
    PatternRenderOptions o = exact();
    o.ambient = Eigen::Vector3d::Constant(20.0);
    o.projector_gain = Eigen::Vector3d::Constant(0.4);
    const PatternRenderer renderer(scene, o);
    const PatternTruth& t = renderer.truth();
    const cv::Mat frame = renderer.render(uniform_pattern(CV_8UC3, cv::Scalar::all(255)));
    int shadowed = 0, lit = 0, disagree = 0, dark_wrong = 0, bright_wrong = 0;
    for (int j = 0; j < t.u.rows; ++j)
      for (int i = 0; i < t.u.cols; ++i) {
        const PixelLight light = light_at(t, j, i);
        if (light == PixelLight::kBackground) continue;
        const cv::Vec3d p = t.point.at<cv::Vec3d>(j, i);
        const Eigen::Vector3d P(p[0], p[1], p[2]);
        Eigen::Vector3d normal = P - c.centre;
        normal -= c.axis * c.axis.dot(normal);
        normal.normalize();  // outwards: faces the camera on the visible side
        const double facing = normal.dot((scene.projector.centre() - P).normalized());
        if (std::abs(facing) < 1e-6 || light == PixelLight::kOutsideProjector) continue;
        const bool expect_shadow = facing < 0.0;
        disagree += expect_shadow != (light == PixelLight::kShadowed);
        shadowed += light == PixelLight::kShadowed;
        lit += light == PixelLight::kLit;
        // The frame: ambient only in the shadow, 20 + 0.4 * 255 = 122 in the light.
        const cv::Vec3b bgr = frame.at<cv::Vec3b>(j, i);
        if (light == PixelLight::kShadowed && bgr != cv::Vec3b(20, 20, 20)) ++dark_wrong;
        if (lit_inside(t, j, i) && bgr != cv::Vec3b(122, 122, 122)) ++bright_wrong;
      }
    EXPECT_EQ(disagree, 0) << c.name;
    EXPECT_GT(shadowed, 100) << c.name;
    EXPECT_GT(lit, 1000) << c.name;
    // Pixels at a shadow's edge mix; n = 1 has one ray per pixel, so none do.
    EXPECT_EQ(dark_wrong, 0) << c.name;
    EXPECT_EQ(bright_wrong, 0) << c.name;
  }
}

// ---- Colour ----

TEST(PatternRender, RedSurfaceUnderWhiteLightIsRedOnly) {
  const PatternScene scene = scene_with(tilted_plane());
  PatternRenderOptions o = exact();
  o.reflectance = Eigen::Vector3d(1.0, 0.0, 0.0);
  const PatternRenderer renderer(scene, o);
  for (const cv::Mat& white : {uniform_pattern(CV_8UC3, cv::Scalar::all(255)),
                               uniform_pattern(CV_8UC1, cv::Scalar(255))}) {
    const cv::Mat frame = renderer.render(white);
    ASSERT_EQ(frame.type(), CV_8UC3);
    int wrong = 0, lit = 0;
    for (int j = 0; j < frame.rows; ++j)
      for (int i = 0; i < frame.cols; ++i) {
        const cv::Vec3b bgr = frame.at<cv::Vec3b>(j, i);
        if (bgr[0] != 0 || bgr[1] != 0) ++wrong;  // blue and green: nothing, anywhere
        if (light_at(renderer.truth(), j, i) == PixelLight::kLit) {
          ++lit;
          if (bgr[2] != 255) ++wrong;
        }
      }
    EXPECT_GT(lit, 1000);
    EXPECT_EQ(wrong, 0);
  }
}

TEST(PatternRender, CrosstalkMixesChannelsAsTheMatrixSays) {
  const PatternScene scene = scene_with(tilted_plane());
  PatternRenderOptions o = exact();
  o.crosstalk << 0.9, 0.1, 0.0, 0.3, 0.8, 0.05, 0.1, 0.2, 0.7;
  const PatternRenderer colour(scene, o);
  o.colour_camera = false;
  const PatternRenderer grey(scene, o);
  struct Case {
    cv::Scalar bgr;
    Eigen::Vector3d rgb;
  };
  for (const Case& c : {Case{cv::Scalar(0, 0, 200), Eigen::Vector3d(200, 0, 0)},
                        Case{cv::Scalar(0, 150, 0), Eigen::Vector3d(0, 150, 0)},
                        Case{cv::Scalar(90, 40, 10), Eigen::Vector3d(10, 40, 90)}}) {
    const Eigen::Vector3d expected = o.crosstalk * c.rgb;
    const double expected_grey = Eigen::Vector3d(0.299, 0.587, 0.114).dot(expected);
    const cv::Mat pattern = uniform_pattern(CV_8UC3, c.bgr);
    const cv::Mat a = colour.render(pattern), b = grey.render(pattern);
    ASSERT_EQ(b.type(), CV_8UC1);
    double worst = 0.0, worst_grey = 0.0;
    for (int j = 0; j < a.rows; ++j)
      for (int i = 0; i < a.cols; ++i) {
        if (light_at(colour.truth(), j, i) != PixelLight::kLit) continue;
        const cv::Vec3b bgr = a.at<cv::Vec3b>(j, i);
        for (int ch = 0; ch < 3; ++ch)
          worst = std::max(worst, std::abs(bgr[2 - ch] - expected[ch]));
        worst_grey = std::max(worst_grey, std::abs(b.at<std::uint8_t>(j, i) - expected_grey));
      }
    EXPECT_LE(worst, 0.5 + 1e-3);
    EXPECT_LE(worst_grey, 0.5 + 1e-3);
  }
}

TEST(PatternRender, TextureGivesTheReflectanceInBgr) {
  const PatternScene scene = scene_with(tilted_plane());
  PatternRenderOptions o = exact();
  o.texture = cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 255, 51));  // BGR: green 1, red 0.2
  const PatternRenderer renderer(scene, o);
  const cv::Mat frame = renderer.render(uniform_pattern(CV_8UC1, cv::Scalar(250)));
  int wrong = 0, lit = 0;
  for (int j = 0; j < frame.rows; ++j)
    for (int i = 0; i < frame.cols; ++i) {
      if (light_at(renderer.truth(), j, i) != PixelLight::kLit) continue;
      ++lit;
      if (frame.at<cv::Vec3b>(j, i) != cv::Vec3b(0, 250, 50)) ++wrong;
    }
  EXPECT_GT(lit, 1000);
  EXPECT_EQ(wrong, 0);
}

// ---- Projector response and defocus ----

TEST(PatternRender, ProjectorGammaAndGain) {
  const PatternScene scene = scene_with(tilted_plane());
  PatternRenderOptions o = exact();
  o.projector_gamma = Eigen::Vector3d(2.2, 1.0, 0.5);
  o.projector_gain = Eigen::Vector3d(0.8, 0.5, 1.0);
  const PatternRenderer renderer(scene, o);
  const cv::Mat frame = renderer.render(uniform_pattern(CV_8UC1, cv::Scalar(128)));
  Eigen::Vector3d expected;
  for (int ch = 0; ch < 3; ++ch)
    expected[ch] = o.projector_gain[ch] * 255.0 * std::pow(128.0 / 255.0, o.projector_gamma[ch]);
  double worst = 0.0;
  for (int j = 0; j < frame.rows; ++j)
    for (int i = 0; i < frame.cols; ++i) {
      if (light_at(renderer.truth(), j, i) != PixelLight::kLit) continue;
      const cv::Vec3b bgr = frame.at<cv::Vec3b>(j, i);
      for (int ch = 0; ch < 3; ++ch) worst = std::max(worst, std::abs(bgr[2 - ch] - expected[ch]));
    }
  EXPECT_LE(worst, 0.5 + 1e-3);
}

TEST(PatternRender, ProjectorDefocusBlursAStep) {
  const PatternScene scene = scene_with(tilted_plane());
  cv::Mat step(128, 256, CV_8UC1, cv::Scalar(0));
  step.colRange(128, 256).setTo(255);
  for (const double sigma : {0.0, 2.0}) {
    PatternRenderOptions o = exact();
    o.colour_camera = false;
    o.projector_blur_sigma = sigma;
    const PatternRenderer renderer(scene, o);
    const PatternTruth& t = renderer.truth();
    const cv::Mat frame = renderer.render(step);
    double worst = 0.0;
    int graded = 0;
    for (int j = 0; j < t.u.rows; ++j)
      for (int i = 0; i < t.u.cols; ++i) {
        const double u = t.u.at<double>(j, i), v = t.v.at<double>(j, i);
        if (!lit_inside(t, j, i) || u < 20 || u > 236 || v < 20 || v > 108) continue;
        // Without defocus: bilinear between the centres 127.5 and 128.5. With it: a blurred
        // step, 255 Phi((u - 128) / sigma), to the bilinear interpolation's curvature error.
        const double expected =
            sigma == 0.0 ? 255.0 * std::clamp(u - 127.5, 0.0, 1.0)
                         : 255.0 * 0.5 * std::erfc(-(u - 128.0) / (sigma * std::sqrt(2.0)));
        const double g = frame.at<std::uint8_t>(j, i);
        worst = std::max(worst, std::abs(g - expected));
        graded += g > 10 && g < 245;
      }
    EXPECT_LE(worst, sigma == 0.0 ? 0.5 + 1e-3 : 3.0) << "sigma = " << sigma;
    if (sigma > 0.0) {
      EXPECT_GT(graded, 100);  // the graded band, about 4 sigma wide, is seen
    }
  }
}

// ---- Noise and determinism ----

TEST(PatternRender, DeterministicPerSeedAndFrame) {
  const PatternScene scene = scene_with(ball());
  PatternRenderOptions o;  // default noise
  const PatternRenderer a(scene, o), b(scene, o);
  const cv::Mat pattern = column_ramp();
  const cv::Mat f0 = a.render(pattern, 0);
  EXPECT_EQ(cv::norm(f0, a.render(pattern, 0), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(f0, b.render(pattern, 0), cv::NORM_INF), 0.0);
  const std::vector<cv::Mat> sequence = a.render(std::vector<cv::Mat>{pattern, pattern}, 4);
  EXPECT_EQ(cv::norm(sequence[1], a.render(pattern, 5), cv::NORM_INF), 0.0);
  // Another frame index, another seed: other noise in most pixels.
  cv::Mat differs;
  cv::compare(f0, a.render(pattern, 1), differs, cv::CMP_NE);
  EXPECT_GT(cv::countNonZero(differs.reshape(1)), int(0.5 * differs.total() * 3));
  o.seed = 2;
  cv::compare(f0, PatternRenderer(scene, o).render(pattern, 0), differs, cv::CMP_NE);
  EXPECT_GT(cv::countNonZero(differs.reshape(1)), int(0.5 * differs.total() * 3));
}

TEST(PatternRender, NoiseHasTheStatedVariance) {
  const PatternScene scene = scene_with(tilted_plane());
  PatternRenderOptions o = exact();
  o.read_noise = 3.0;
  o.electrons_per_grey = 10.0;  // variance 9 + 100 / 10 = 19 at grey 100
  o.colour_camera = false;
  const PatternRenderer renderer(scene, o);
  double sum = 0.0, sum2 = 0.0;
  int count = 0;
  for (std::uint64_t f = 0; f < 4; ++f) {
    const cv::Mat frame = renderer.render(uniform_pattern(CV_8UC1, cv::Scalar(100)), f);
    for (int j = 0; j < frame.rows; ++j)
      for (int i = 0; i < frame.cols; ++i) {
        if (light_at(renderer.truth(), j, i) != PixelLight::kLit) continue;
        const double e = frame.at<std::uint8_t>(j, i) - 100.0;
        sum += e, sum2 += e * e, ++count;
      }
  }
  ASSERT_GT(count, 50000);
  const double mean = sum / count, variance = sum2 / count - mean * mean;
  EXPECT_LT(std::abs(mean), 0.05);
  // Quantisation adds 1/12; the sample variance of > 50 000 values is within 3 %.
  EXPECT_NEAR(variance, 19.0 + 1.0 / 12.0, 0.03 * 19.0);
}

// ---- Errors ----

TEST(PatternRender, BadOptionsNameTheirField) {
  const PatternScene scene = scene_with(tilted_plane());
  struct Case {
    const char* field;
    void (*spoil)(PatternRenderOptions&);
  };
  const Case cases[] = {
      {"supersampling", [](PatternRenderOptions& o) { o.supersampling = 0; }},
      {"supersampling", [](PatternRenderOptions& o) { o.supersampling = 9; }},
      {"reflectance", [](PatternRenderOptions& o) { o.reflectance.y() = 1.5; }},
      {"texture", [](PatternRenderOptions& o) { o.texture = cv::Mat(2, 2, CV_32F); }},
      {"texture_scale", [](PatternRenderOptions& o) { o.texture_scale = 0.0; }},
      {"reference_distance", [](PatternRenderOptions& o) { o.reference_distance = -1.0; }},
      {"projector_gamma", [](PatternRenderOptions& o) { o.projector_gamma.z() = 0.0; }},
      {"projector_gain", [](PatternRenderOptions& o) { o.projector_gain.x() = -0.1; }},
      {"projector_blur_sigma", [](PatternRenderOptions& o) { o.projector_blur_sigma = NAN; }},
      {"crosstalk", [](PatternRenderOptions& o) { o.crosstalk(1, 2) = -0.1; }},
      {"ambient", [](PatternRenderOptions& o) { o.ambient.x() = -1.0; }},
      {"blur_sigma", [](PatternRenderOptions& o) { o.blur_sigma = -1.0; }},
      {"read_noise", [](PatternRenderOptions& o) { o.read_noise = INFINITY; }},
      {"electrons_per_grey", [](PatternRenderOptions& o) { o.electrons_per_grey = -1.0; }},
  };
  for (const Case& c : cases) {
    PatternRenderOptions o;
    c.spoil(o);
    try {
      PatternRenderer r(scene, o);
      ADD_FAILURE() << c.field << ": accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("pattern_render.") + c.field + ":"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_NO_THROW(PatternRenderer(scene, PatternRenderOptions{}));
}

TEST(PatternRender, ProjectorThatDoesNotSeeTheSurface) {
  const std::string message = "the projector does not see the surface";
  auto throws_message = [&](const PatternScene& scene) {
    try {
      PatternRenderer r(scene, exact());
      return false;
    } catch (const std::invalid_argument& e) {
      return std::string(e.what()).find(message) != std::string::npos;
    }
  };
  // Turned away (looking along -z of the camera).
  EXPECT_TRUE(throws_message(
      scene_with(tilted_plane(), small_camera(),
                 aimed_projector(default_projector().lens, Eigen::Vector3d(0.2, 0, 0),
                                 Eigen::Vector3d(0.2, 0, -1)))));
  // Behind the plane (lights the other side), and a camera that sees no surface at all.
  EXPECT_TRUE(throws_message(
      scene_with(tilted_plane(), small_camera(),
                 aimed_projector(default_projector().lens, Eigen::Vector3d(0.0, 0, 2.0),
                                 Eigen::Vector3d(0.0, 0, 0.0)))));
  EXPECT_TRUE(throws_message(scene_with(sphere<double>(Eigen::Vector3d(0, 0, -3), 0.5))));
  // A camera inside a sphere, the projector outside: the inner wall faces the projector, but
  // its light is stopped by the near wall (the shadow ray, not the facing test, says so).
  const Surface<double> shell = sphere<double>(Eigen::Vector3d(0, 0, 0.3), 1.0);
  const PinholeCamera<double>& lens = default_projector().lens;
  EXPECT_TRUE(throws_message(scene_with(
      shell, small_camera(), aimed_projector(lens, Eigen::Vector3d(0.1, 0, -1.5), {0, 0, 1}))));
  // The same shell with the projector inside: lit.
  EXPECT_FALSE(throws_message(scene_with(
      shell, small_camera(), aimed_projector(lens, Eigen::Vector3d(0.1, 0, -0.3), {0, 0, 1}))));
  // The default scene is fine.
  EXPECT_FALSE(throws_message(scene_with(tilted_plane())));
}

TEST(PatternRender, PatternOfAnotherSizeOrTypeIsRefused) {
  const PatternRenderer renderer(scene_with(tilted_plane()), exact());
  EXPECT_THROW(renderer.render(cv::Mat(128, 255, CV_8UC1, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(renderer.render(cv::Mat(129, 256, CV_8UC3, cv::Scalar::all(0))),
               std::invalid_argument);
  EXPECT_THROW(renderer.render(cv::Mat(128, 256, CV_16UC1, cv::Scalar(0))), std::invalid_argument);
  try {
    renderer.render(cv::Mat(100, 200, CV_8UC1, cv::Scalar(0)));
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "pattern_render: the pattern is 200x100, the projector 256x128");
  }
  EXPECT_NO_THROW(renderer.render(cv::Mat(128, 256, CV_8UC1, cv::Scalar(0))));
}

}  // namespace
}  // namespace slvs
