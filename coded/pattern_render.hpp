// Synthetic camera frames of projected patterns on a surface, with exact ground truth
// (docs/coded_light.md). Built like vision/render.hpp.
//
// Geometry, once per renderer (camera frame C; the surface is given in the world and pulled back
// through world_from_camera):
//   - one ray per subsample (n x n per camera pixel, at (i + (a + 1/2)/n, j + (b + 1/2)/n) for
//     pixel (i, j)), distortion removed (PinholeCamera::normalised); its first positive hit P on
//     the surface (model/surface.hpp intersect), normal N facing the camera;
//   - P is lit when it is in front of the projector (Z_p > 0), its projector coordinates
//     (u_p, v_p) = Projector::project(P) are inside the projector image, it faces the projector
//     (N . l > 0, l the unit vector from P to the projector centre) and the projector's ray to P
//     meets the surface nowhere before P (else shadowed);
//   - shading factor s = (N . l if cosine_shading, else 1) * ((reference_distance / d)^2 if
//     reference_distance > 0, else 1), d = |P - projector centre| (irradiance of a point source:
//     Lambert's cosine and the inverse-square fall-off, 1 at the reference distance head-on).
// Radiometry, per frame, per channel (R, G, B), the model C = A K P(c) + C0:
//   - c: the pattern (0..255; a grey pattern is white light, c_R = c_G = c_B);
//   - P: the projector's response per projector pixel, P(c) = gain * 255 * (c / 255)^gamma (grey
//     levels); then the optional defocus (Gaussian of projector_blur_sigma projector pixels, zero
//     light outside the projector image); then sampled bilinearly at (u_p, v_p) between projector
//     pixel centres (edge pixels replicated half a pixel outwards);
//   - K: the surface reflectance at P (uniform, or a texture: world (x_w, y_w) over
//     texture_scale, repeated, bilinear, like vision/render.hpp), times s;
//   - per camera pixel: the mean over its n x n subsamples of K s P(c) (0 for a subsample not
//     lit), then A (3x3 crosstalk, camera RGB = A * projector-lit RGB), plus C0 (ambient, grey
//     levels) times the fraction of subsamples that see the surface (a ray missing the surface
//     sees black);
//   - a grey camera (colour_camera = false) takes the luminance Y = 0.299 R + 0.587 G + 0.114 B
//     (ITU-R BT.601, as cv::cvtColor);
//   - camera blur (Gaussian PSF, blur_sigma camera pixels), noise of variance read_noise^2 +
//     value / electrons_per_grey (read and shot, Gaussian), rounded and clamped to 0..255.
// Every vector and the matrix A are in RGB order; images are OpenCV's BGR (CV_8UC3) or CV_8UC1.
//
// Ground truth, at camera pixel CENTRES (the centre ray, whatever n): the surface point, its
// projector coordinates where lit, and what the pixel sees (PixelLight).
//
// Deterministic: frame f of a renderer with seed s draws its noise from std::mt19937_64 seeded
// with a hash of (s, f), turned into normals by vision/frame_noise.hpp (the laser renderer's noise).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include <slvs/coded/projector.hpp>
#include <slvs/model/enum_names.hpp>
#include <slvs/model/surface.hpp>

namespace slvs::inline coded {

struct PatternRenderOptions {
  int supersampling = 2;      // n: n x n rays per camera pixel (1..8)
  bool colour_camera = true;  // CV_8UC3 (BGR) frames; false: CV_8UC1 luminance
  // Surface reflectance K per channel (RGB, each in [0, 1]) when there is no texture.
  Eigen::Vector3d reflectance = Eigen::Vector3d(0.8, 0.8, 0.8);
  // Optional texture (CV_8UC3 BGR or CV_8UC1, reflectance = texel / 255): world point
  // (x_w, y_w, z_w) maps to texel (x_w / texture_scale, y_w / texture_scale), repeated, bilinear.
  cv::Mat texture;
  double texture_scale = 1e-3;  // m per texel
  // Shading factor (see above).
  bool cosine_shading = true;
  double reference_distance = 1.0;  // m; 0: no inverse-square fall-off
  // Projector response per channel (RGB): P(c) = gain * 255 * (c / 255)^gamma.
  Eigen::Vector3d projector_gamma = Eigen::Vector3d::Ones();  // > 0
  Eigen::Vector3d projector_gain = Eigen::Vector3d::Ones();   // >= 0
  double projector_blur_sigma = 0.0;  // defocus, projector pixels (0 = none)
  // Camera: crosstalk A (RGB x RGB) and ambient C0 (grey levels per channel, RGB).
  Eigen::Matrix3d crosstalk = Eigen::Matrix3d::Identity();    // finite, >= 0
  Eigen::Vector3d ambient = Eigen::Vector3d::Constant(10.0);  // >= 0
  double blur_sigma = 0.0;           // Gaussian PSF, camera pixels (0 = none)
  double read_noise = 2.0;           // grey levels (standard deviation)
  double electrons_per_grey = 40.0;  // shot noise variance value / this, grey^2 (0 = none)
  std::uint64_t seed = 1;
};

// Checks the options; throws std::invalid_argument("pattern_render.<field>: ...").
void validate_pattern_render_options(const PatternRenderOptions& options);

// The scene: true camera and projector (the projector posed in the camera frame), the camera's
// pose in the world, the surface in the world.
struct PatternScene {
  PinholeCamera<double> camera;
  Projector<double> projector;
  Pose<double> world_from_camera;
  Surface<double> surface_world = Plane<double>{Eigen::Vector3d(0, 0, -1), 1.0};  // z_w = 1
};

// What a camera pixel centre sees.
enum class PixelLight : std::uint8_t {
  kBackground,        // the camera ray misses the surface
  kLit,               // the surface, lit by the projector
  kShadowed,          // the surface, facing away from the projector or occluded from it
  kOutsideProjector,  // the surface, behind the projector or outside its image
};
constexpr auto names_of(PixelLight) {
  return names_in_order<PixelLight>({"background", "lit", "shadowed", "outside_projector"});
}

// Ground truth at camera pixel centres (camera width x height).
struct PatternTruth {
  cv::Mat u;      // CV_64F: projector u_p of the surface point; NaN unless lit
  cv::Mat v;      // CV_64F: projector v_p; NaN unless lit
  cv::Mat point;  // CV_64FC3: surface point, camera frame, m; NaN where the ray misses
  cv::Mat light;  // CV_8UC1: PixelLight values
  // Shading factor s at the point (CV_64F; 0 unless lit).
  cv::Mat shading;
  int lit_pixels = 0;
};

class PatternRenderer {
 public:
  // Computes the geometry (subsample hits, projector coordinates, shadows, shading, reflectance)
  // and the ground truth. Throws std::invalid_argument on bad options, an empty camera or
  // projector image, or "pattern_render: the projector does not see the surface" when no
  // subsample seen by the camera is lit.
  PatternRenderer(const PatternScene& scene, const PatternRenderOptions& options = {});

  // Frame `frame_index` of a pattern (CV_8UC1 or CV_8UC3 BGR, projector width x height; throws
  // std::invalid_argument otherwise): CV_8UC3 or CV_8UC1 at camera size.
  cv::Mat render(const cv::Mat& pattern, std::uint64_t frame_index = 0) const;
  // A sequence: patterns[k] is rendered as frame first_frame_index + k.
  std::vector<cv::Mat> render(const std::vector<cv::Mat>& patterns,
                              std::uint64_t first_frame_index = 0) const;

  const PatternTruth& truth() const { return truth_; }
  const PatternScene& scene() const { return scene_; }
  const PatternRenderOptions& options() const { return options_; }

 private:
  // One lit subsample: the top-left projector pixel of its bilinear cell (index into the padded
  // light image), the cell weights, and K s / n^2 per channel (RGB).
  struct LitSample {
    std::int32_t cell;
    float ax, ay;
    float weight[3];
  };

  PatternScene scene_;
  PatternRenderOptions options_;
  PatternTruth truth_;
  std::vector<LitSample> samples_;
  std::vector<std::int32_t> first_sample_;  // per camera pixel, then one past the end
  std::vector<float> coverage_;  // per camera pixel: fraction of subsamples on the surface
};

}  // namespace slvs::inline coded
