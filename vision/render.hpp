// Synthetic camera frames of the laser spots, with exact ground truth (docs/images.md).
//
// Physics, per frame (camera frame C, surface and sensor in C):
//   - one ray per subsample (n x n per pixel, at (i + (a + 1/2)/n, j + (b + 1/2)/n) for pixel
//     (i, j)) through the camera, distortion removed (PinholeCamera::normalised);
//   - the ray meets the surface at its first positive root (model/surface.hpp intersect); the
//     radiance there is albedo * (ambient + light * max(0, n . l)) with n the normal facing the
//     camera and l the light direction (a directional light fixed in the camera frame); a ray that
//     misses the surface sees black;
//   - each laser k adds its spot, where its ray meets the surface at P_k (cast_spot), unless the
//     camera's ray to P_k meets the surface first (occluded). The beam is a Gaussian of 1/e^2
//     radius w (w^2 = w0^2 + (divergence * mu)^2), i.e. sigma = w / 2 across the beam. On the
//     surface its footprint is elongated by 1/cos(incidence) along the incidence direction
//     projected on the tangent plane; the peak irradiance is laser_irradiance * cos(incidence) *
//     (w0 / w)^2. SpotShape::kImageGaussian (default) maps the footprint into the image with the
//     local Jacobian of the projection at P_k: an elliptical Gaussian centred exactly on the true
//     pixel, covariance J S J'. SpotShape::kBeamProfile instead evaluates the beam at each
//     subsample's own surface point (exact footprint, perspective included);
//   - grey = exposure * mean radiance over the subsamples, optionally blurred (Gaussian PSF of
//     blur_sigma pixels), plus noise of variance read_noise^2 + grey / electrons_per_grey (read
//     and shot noise, Gaussian approximation), rounded and clamped to 0..255 (CV_8UC1).
// Pixel convention: pixel (i, j) covers [i, i + 1) x [j, j + 1), so its centre is (i + 0.5,
// j + 0.5), matching PinholeCamera (u0 = 320 is the centre of a 640 wide image).
//
// Deterministic: frame f of a renderer with seed s draws its noise from std::mt19937_64 seeded
// with a hash of (s, f); the same (pose, options, seed, f) gives the same image bit for bit.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include <slvs/model/spot.hpp>
#include <slvs/servo/servo_system.hpp>

namespace slvs::inline vision {

enum class SpotShape { kImageGaussian, kBeamProfile };

struct RenderOptions {
  int supersampling = 2;         // n: n x n rays per pixel (1..8)
  double beam_radius = 1.5e-3;   // w0, 1/e^2 radius of the beam, m
  double beam_divergence = 0.0;  // half-angle, rad: w(mu)^2 = w0^2 + (divergence * mu)^2
  SpotShape spot_shape = SpotShape::kImageGaussian;
  double laser_irradiance = 1.0;  // peak spot irradiance at normal incidence (light units)
  double albedo = 0.6;            // uniform albedo (when there is no texture)
  // Optional texture (CV_8UC1, albedo = texel / 255): world point (x_w, y_w, z_w) maps to texel
  // (x_w / texture_scale, y_w / texture_scale), repeated, bilinear.
  cv::Mat texture;
  double texture_scale = 1e-3;  // m per texel
  double ambient = 0.2;         // ambient irradiance
  double light = 0.3;           // directional light irradiance
  Eigen::Vector3d light_direction = Eigen::Vector3d(0.0, 0.0, -1.0);  // towards the light, C
  double exposure = 255.0;           // grey levels per unit radiance (albedo x irradiance)
  double blur_sigma = 0.0;           // Gaussian PSF, pixels (0 = none)
  double read_noise = 2.0;           // grey levels (standard deviation)
  double electrons_per_grey = 40.0;  // shot noise variance grey / this, grey^2 (0 = none)
  bool lens_distortion = true;  // false: render (and give the truth) without the camera's k1 k2
  std::uint64_t seed = 1;
};

// Checks the options; throws std::invalid_argument naming the field.
void validate_render_options(const RenderOptions& options);

// Ground truth of one laser spot in a frame.
struct SpotTruth {
  SpotStatus status = SpotStatus::kMissesSurface;  // cast_spot with the rendering camera
  bool occluded = false;  // the camera's ray to the spot meets the surface first
  bool visible = false;   // status == kVisible && !occluded: the centre is in the image
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();       // exact centre = Spot::pixel (px)
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  // footprint in the image, px^2 (blur in)
  double peak = 0.0;           // expected spot peak above the background, grey levels
  double background = 0.0;     // expected background grey level at the spot
  double incidence_deg = 0.0;  // beam vs surface normal
  double beam_radius = 0.0;    // 1/e^2 radius at the spot, m
  double depth = 0.0;          // Z of the spot, m
  double border_margin = 0.0;  // PinholeCamera::border_margin of the centre, px
  bool drawn = false;          // the footprint touches the image and is not occluded
};

struct RenderedFrame {
  cv::Mat image;                 // CV_8UC1, camera width x height
  std::vector<SpotTruth> truth;  // one per laser
};

class Renderer {
 public:
  // camera: the TRUE camera (what makes the pixels). Throws std::invalid_argument.
  explicit Renderer(const PinholeCamera<double>& camera, const RenderOptions& options = {});

  // Frame `frame_index` at a world-from-camera pose.
  RenderedFrame render(const Pose<double>& pose, const Surface<double>& surface_world,
                       const LaserSensor<double>& sensor, std::uint64_t frame_index = 0) const;

  // The ground truth alone (no image), same conventions.
  std::vector<SpotTruth> truth(const Pose<double>& pose, const Surface<double>& surface_world,
                               const LaserSensor<double>& sensor) const;

  // The camera the renderer uses (the given one, without distortion if !lens_distortion).
  const PinholeCamera<double>& camera() const { return camera_; }
  const RenderOptions& options() const { return options_; }

 private:
  struct SpotDraw;
  std::vector<SpotTruth> truth_in_camera(const Pose<double>& pose, const Surface<double>& surface_c,
                                         const LaserSensor<double>& sensor,
                                         std::vector<SpotDraw>* draws) const;

  PinholeCamera<double> camera_;
  RenderOptions options_;
  cv::Mat texture_;          // CV_32F albedo
  std::vector<float> rays_;  // normalised (x, y) per subsample, only with distortion
};

// The frame the servo system's truth would see at `pose` (true camera, true sensor, surface).
RenderedFrame render_frame(const ServoSystem& system, const Pose<double>& pose,
                           const RenderOptions& options = {}, std::uint64_t frame_index = 0);

// The bytes of a PNG file of `image` (any OpenCV image imwrite accepts), for write_file_atomic.
// Throws OutputError("<context>: PNG encoding failed").
std::string encode_png(const cv::Mat& image, const std::string& context);

}  // namespace slvs::inline vision
