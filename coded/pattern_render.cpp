#include <slvs/coded/pattern_render.hpp>

#include <slvs/vision/frame_noise.hpp>
#include <slvs/vision/texture_cell.hpp>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

namespace slvs::inline coded {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <class T>
std::string str(const T& v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string str(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

void require(bool ok, const std::string& field, const std::string& rule, const std::string& got) {
  if (!ok) throw std::invalid_argument("pattern_render." + field + ": " + rule + ", got " + got);
}

bool finite_non_negative(double v) {
  return std::isfinite(v) && v >= 0.0;
}

// What a camera ray (from the camera centre, unit direction) sees.
struct RayGeometry {
  PixelLight light = PixelLight::kBackground;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector2d projector_px = Eigen::Vector2d::Zero();
  double shading = 0.0;
};

RayGeometry trace(const Surface<double>& surface_c, const Projector<double>& projector,
                  const PatternRenderOptions& o, const Eigen::Vector3d& direction) {
  RayGeometry g;
  const RayHit<double> hit = intersect(surface_c, Eigen::Vector3d::Zero().eval(), direction);
  if (hit.status != RayHitStatus::kHit) return g;
  g.point = hit.mu * direction;
  Eigen::Vector3d normal = unit_normal(surface_c, g.point);
  if (normal.dot(direction) > 0.0) normal = -normal;  // faces the camera
  g.light = PixelLight::kOutsideProjector;
  if (!projector.in_front(g.point)) return g;
  g.projector_px = projector.project(g.point);
  if (!projector.in_image(g.projector_px)) return g;
  g.light = PixelLight::kShadowed;
  Eigen::Vector3d to_projector = projector.centre() - g.point;
  const double distance = to_projector.norm();
  to_projector /= distance;
  const double cosine = normal.dot(to_projector);
  if (!(cosine > 0.0)) return g;  // faces away from the projector (attached shadow)
  const RayHit<double> first = intersect(surface_c, projector.centre(), (-to_projector).eval());
  if (first.status == RayHitStatus::kHit && first.mu < distance * (1.0 - 1e-7)) return g;
  g.light = PixelLight::kLit;
  g.shading = o.cosine_shading ? cosine : 1.0;
  if (o.reference_distance > 0.0) g.shading *= std::pow(o.reference_distance / distance, 2);
  return g;
}

// Reflectance K (RGB) at a camera-frame point.
struct Reflectance {
  const PatternRenderOptions& o;
  const cv::Mat& texture;  // CV_32FC3 RGB in [0, 1], or empty
  const Pose<double>& world_from_camera;

  Eigen::Vector3d at(const Eigen::Vector3d& P_c) const {
    if (texture.empty()) return o.reflectance;
    const Eigen::Vector3d Pw = world_from_camera.transform(P_c);
    const TexelCell t = texel_cell(texture, o.texture_scale, Pw.x(), Pw.y());
    const double ax = t.ax, ay = t.ay;
    const cv::Vec3f& a = texture.at<cv::Vec3f>(t.y0, t.x0);
    const cv::Vec3f& b = texture.at<cv::Vec3f>(t.y0, t.x1);
    const cv::Vec3f& c = texture.at<cv::Vec3f>(t.y1, t.x0);
    const cv::Vec3f& d = texture.at<cv::Vec3f>(t.y1, t.x1);
    Eigen::Vector3d k;
    for (int ch = 0; ch < 3; ++ch)
      k[ch] = (1 - ay) * ((1 - ax) * a[ch] + ax * b[ch]) + ay * ((1 - ax) * c[ch] + ax * d[ch]);
    return k;
  }
};

// The unit camera ray through pixel coordinates (u, v): PinholeCamera::normalised's fixed point,
// by Newton's method stopped once converged (|residual| < 1e-14) instead of after 20 steps.
Eigen::Vector3d unit_ray(const PinholeCamera<double>& camera, double u, double v) {
  const Eigen::Vector2d xd((u - camera.u0) / camera.fx, (v - camera.v0) / camera.fy);
  Eigen::Vector2d x = xd;
  if (camera.has_distortion()) {
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector2d r = camera.distort(x) - xd;
      if (r.squaredNorm() < 1e-28) break;
      x -= camera.distortion_jacobian(x).inverse() * r;
    }
  }
  return Eigen::Vector3d(x.x(), x.y(), 1.0).normalized();
}

}  // namespace

void validate_pattern_render_options(const PatternRenderOptions& o) {
  require(o.supersampling >= 1 && o.supersampling <= 8, "supersampling", "must be in 1..8",
          str(o.supersampling));
  require(o.reflectance.allFinite() && o.reflectance.minCoeff() >= 0.0 &&
              o.reflectance.maxCoeff() <= 1.0,
          "reflectance", "must be in [0, 1] per channel", str(o.reflectance));
  require(o.texture.empty() ||
              ((o.texture.type() == CV_8UC3 || o.texture.type() == CV_8UC1) && o.texture.rows > 0),
          "texture", "must be CV_8UC3 or CV_8UC1", "type " + str(o.texture.type()));
  require(std::isfinite(o.texture_scale) && o.texture_scale > 0.0, "texture_scale", "must be > 0",
          str(o.texture_scale));
  require(finite_non_negative(o.reference_distance), "reference_distance", "must be >= 0",
          str(o.reference_distance));
  require(o.projector_gamma.allFinite() && o.projector_gamma.minCoeff() > 0.0, "projector_gamma",
          "must be > 0 per channel", str(o.projector_gamma));
  require(o.projector_gain.allFinite() && o.projector_gain.minCoeff() >= 0.0, "projector_gain",
          "must be >= 0 per channel", str(o.projector_gain));
  require(finite_non_negative(o.projector_blur_sigma), "projector_blur_sigma", "must be >= 0",
          str(o.projector_blur_sigma));
  require(o.crosstalk.allFinite() && o.crosstalk.minCoeff() >= 0.0, "crosstalk",
          "must be finite and >= 0", "min " + str(o.crosstalk.minCoeff()));
  require(o.ambient.allFinite() && o.ambient.minCoeff() >= 0.0, "ambient",
          "must be >= 0 per channel", str(o.ambient));
  require(finite_non_negative(o.blur_sigma), "blur_sigma", "must be >= 0", str(o.blur_sigma));
  require(finite_non_negative(o.read_noise), "read_noise", "must be >= 0", str(o.read_noise));
  require(finite_non_negative(o.electrons_per_grey), "electrons_per_grey", "must be >= 0",
          str(o.electrons_per_grey));
}

PatternRenderer::PatternRenderer(const PatternScene& scene, const PatternRenderOptions& options)
    : scene_(scene), options_(options) {
  validate_pattern_render_options(options_);
  const PinholeCamera<double>& camera = scene_.camera;
  const Projector<double>& projector = scene_.projector;
  if (camera.width < 1 || camera.height < 1)
    throw std::invalid_argument("pattern_render: the camera has an empty image (" +
                                str(camera.width) + "x" + str(camera.height) + ")");
  if (projector.lens.width < 1 || projector.lens.height < 1)
    throw std::invalid_argument("pattern_render: the projector has an empty image (" +
                                str(projector.lens.width) + "x" + str(projector.lens.height) + ")");
  cv::Mat texture;  // CV_32FC3 RGB
  if (!options_.texture.empty()) {
    cv::Mat rgb;
    if (options_.texture.channels() == 1)
      cv::cvtColor(options_.texture, rgb, cv::COLOR_GRAY2RGB);
    else
      cv::cvtColor(options_.texture, rgb, cv::COLOR_BGR2RGB);
    rgb.convertTo(texture, CV_32FC3, 1.0 / 255.0);
  }
  const Surface<double> surface_c = pulled_back(scene_.surface_world, scene_.world_from_camera);
  const Reflectance reflectance{options_, texture, scene_.world_from_camera};
  const int W = camera.width, H = camera.height, n = options_.supersampling;
  const int Wp = projector.lens.width;
  const double inv = 1.0 / (n * n);

  // Ground truth at the pixel centres.
  truth_.u.create(H, W, CV_64F);
  truth_.v.create(H, W, CV_64F);
  truth_.point.create(H, W, CV_64FC3);
  truth_.light.create(H, W, CV_8UC1);
  truth_.shading.create(H, W, CV_64F);
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      const RayGeometry g =
          trace(surface_c, projector, options_, unit_ray(camera, i + 0.5, j + 0.5));
      const bool lit = g.light == PixelLight::kLit;
      truth_.light.at<std::uint8_t>(j, i) = std::uint8_t(g.light);
      truth_.u.at<double>(j, i) = lit ? g.projector_px.x() : kNaN;
      truth_.v.at<double>(j, i) = lit ? g.projector_px.y() : kNaN;
      truth_.shading.at<double>(j, i) = g.shading;
      truth_.point.at<cv::Vec3d>(j, i) = g.light == PixelLight::kBackground
                                             ? cv::Vec3d(kNaN, kNaN, kNaN)
                                             : cv::Vec3d(g.point.x(), g.point.y(), g.point.z());
      truth_.lit_pixels += lit;
    }

  // Subsamples.
  first_sample_.assign(std::size_t(W) * H + 1, 0);
  coverage_.assign(std::size_t(W) * H, 0.0f);
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      const std::size_t pixel = std::size_t(j) * W + i;
      first_sample_[pixel] = std::int32_t(samples_.size());
      int seen = 0;
      for (int b = 0; b < n; ++b)
        for (int a = 0; a < n; ++a) {
          const RayGeometry g = trace(surface_c, projector, options_,
                                      unit_ray(camera, i + (a + 0.5) / n, j + (b + 0.5) / n));
          if (g.light == PixelLight::kBackground) continue;
          ++seen;
          if (g.light != PixelLight::kLit) continue;
          const double tx = g.projector_px.x() - 0.5, ty = g.projector_px.y() - 0.5;
          const double x0 = std::floor(tx), y0 = std::floor(ty);
          LitSample s;
          s.cell = std::int32_t((y0 + 1) * (Wp + 2) + (x0 + 1));  // padded by one pixel
          s.ax = float(tx - x0);
          s.ay = float(ty - y0);
          const Eigen::Vector3d k = reflectance.at(g.point) * (g.shading * inv);
          for (int ch = 0; ch < 3; ++ch) s.weight[ch] = float(k[ch]);
          samples_.push_back(s);
        }
      coverage_[pixel] = float(seen * inv);
    }
  first_sample_.back() = std::int32_t(samples_.size());
  if (samples_.empty())
    throw std::invalid_argument(
        "pattern_render: the projector does not see the surface (no "
        "point seen by the camera is lit)");
}

cv::Mat PatternRenderer::render(const cv::Mat& pattern, std::uint64_t frame_index) const {
  const PatternRenderOptions& o = options_;
  const int Wp = scene_.projector.lens.width, Hp = scene_.projector.lens.height;
  if (pattern.type() != CV_8UC1 && pattern.type() != CV_8UC3)
    throw std::invalid_argument(
        "pattern_render: the pattern must be CV_8UC1 or CV_8UC3, got type " + str(pattern.type()));
  if (pattern.cols != Wp || pattern.rows != Hp)
    throw std::invalid_argument("pattern_render: the pattern is " + str(pattern.cols) + "x" +
                                str(pattern.rows) + ", the projector " + str(Wp) + "x" + str(Hp));

  // The projector's light per projector pixel (RGB, grey levels), defocused, padded.
  float lut[3][256];
  for (int ch = 0; ch < 3; ++ch)
    for (int c = 0; c < 256; ++c)
      lut[ch][c] = float(o.projector_gain[ch] * 255.0 * std::pow(c / 255.0, o.projector_gamma[ch]));
  cv::Mat light(Hp + 2, Wp + 2, CV_32FC3);  // padded by one pixel for the bilinear cells
  cv::Mat emitted = light(cv::Rect(1, 1, Wp, Hp));
  for (int j = 0; j < Hp; ++j) {
    const std::uint8_t* in = pattern.ptr<std::uint8_t>(j);
    float* out = emitted.ptr<float>(j);
    if (pattern.channels() == 1) {
      for (int i = 0; i < Wp; ++i)
        for (int ch = 0; ch < 3; ++ch) out[3 * i + ch] = lut[ch][in[i]];
    } else {
      for (int i = 0; i < Wp; ++i)
        for (int ch = 0; ch < 3; ++ch) out[3 * i + ch] = lut[ch][in[3 * i + 2 - ch]];  // BGR in
    }
  }
  if (o.projector_blur_sigma > 0.0) {
    const int k = 2 * int(std::ceil(4.0 * o.projector_blur_sigma)) + 1;
    cv::GaussianBlur(emitted, emitted, cv::Size(k, k), o.projector_blur_sigma,
                     o.projector_blur_sigma, cv::BORDER_CONSTANT | cv::BORDER_ISOLATED);
  }
  for (int j = 1; j <= Hp; ++j) {  // replicate the edge pixels into the padding
    cv::Vec3f* row = light.ptr<cv::Vec3f>(j);
    row[0] = row[1];
    row[Wp + 1] = row[Wp];
  }
  light.row(1).copyTo(light.row(0));
  light.row(Hp).copyTo(light.row(Hp + 1));
  const float* L = light.ptr<float>(0);
  const std::size_t stride = std::size_t(Wp + 2) * 3;

  // C = A K P(c) + C0 per camera pixel.
  const int W = scene_.camera.width, H = scene_.camera.height;
  const bool colour = o.colour_camera;
  const Eigen::Matrix3f A = o.crosstalk.cast<float>();
  const Eigen::Vector3f C0 = o.ambient.cast<float>();
  const Eigen::RowVector3f luminance(0.299f, 0.587f, 0.114f);
  cv::Mat value(H, W, colour ? CV_32FC3 : CV_32FC1);
  for (int j = 0; j < H; ++j) {
    float* out = value.ptr<float>(j);
    for (int i = 0; i < W; ++i) {
      const std::size_t pixel = std::size_t(j) * W + i;
      Eigen::Vector3f acc = Eigen::Vector3f::Zero();
      for (std::int32_t k = first_sample_[pixel]; k < first_sample_[pixel + 1]; ++k) {
        const LitSample& s = samples_[k];
        const float* p00 = L + std::size_t(s.cell) * 3;
        const float* p10 = p00 + stride;
        const float w00 = (1 - s.ax) * (1 - s.ay), w01 = s.ax * (1 - s.ay);
        const float w10 = (1 - s.ax) * s.ay, w11 = s.ax * s.ay;
        for (int ch = 0; ch < 3; ++ch)
          acc[ch] += s.weight[ch] *
                     (w00 * p00[ch] + w01 * p00[ch + 3] + w10 * p10[ch] + w11 * p10[ch + 3]);
      }
      const Eigen::Vector3f rgb = A * acc + C0 * coverage_[pixel];
      if (colour)
        for (int ch = 0; ch < 3; ++ch) out[3 * i + ch] = rgb[2 - ch];  // BGR out
      else
        out[i] = luminance * rgb;
    }
  }
  if (o.blur_sigma > 0.0) {
    const int k = 2 * int(std::ceil(4.0 * o.blur_sigma)) + 1;
    cv::GaussianBlur(value, value, cv::Size(k, k), o.blur_sigma, o.blur_sigma,
                     cv::BORDER_REPLICATE);
  }

  // Noise, quantisation.
  const cv::Mat frame =
      expose_with_noise(value, 1.0, o.read_noise, o.electrons_per_grey, o.seed, frame_index);
  return frame;
}

std::vector<cv::Mat> PatternRenderer::render(const std::vector<cv::Mat>& patterns,
                                             std::uint64_t first_frame_index) const {
  std::vector<cv::Mat> frames;
  frames.reserve(patterns.size());
  for (std::size_t k = 0; k < patterns.size(); ++k)
    frames.push_back(render(patterns[k], first_frame_index + k));
  return frames;
}

}  // namespace slvs::inline coded
