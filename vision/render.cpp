#include <slvs/vision/render.hpp>

#include <slvs/vision/frame_noise.hpp>
#include <slvs/vision/texture_cell.hpp>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>

#include <slvs/io/output_files.hpp>

namespace slvs::inline vision {

namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("render options: " + message);
}

bool finite_positive(double v) {
  return std::isfinite(v) && v > 0.0;
}
bool finite_non_negative(double v) {
  return std::isfinite(v) && v >= 0.0;
}

// Inverse of PinholeCamera::pixel for the distortion (Newton from a warm start, same fixed
// point as PinholeCamera::normalised).
Eigen::Vector2d undistort(const PinholeCamera<double>& cam, const Eigen::Vector2d& px,
                          Eigen::Vector2d x) {
  const Eigen::Vector2d xd((px.x() - cam.u0) / cam.fx, (px.y() - cam.v0) / cam.fy);
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector2d r = cam.distort(x) - xd;
    if (r.squaredNorm() < 1e-28) break;
    x -= cam.distortion_jacobian(x).inverse() * r;
  }
  return x;
}

// First hit of the ray t * dir (t > 0) from the optical centre; the normal faces the camera.
inline bool hit_surface(const Plane<double>& s, const Eigen::Vector3d& dir, double& t,
                        Eigen::Vector3d& normal) {
  // intersect() with O = 0, inlined.
  const double nu = s.n.dot(dir);
  if (std::abs(nu) < kParallelTolerance) return false;
  t = -s.d / nu;
  if (!(t > 0.0)) return false;
  normal = nu < 0.0 ? s.n : Eigen::Vector3d(-s.n);
  return true;
}

inline bool hit_surface(const Quadric<double>& s, const Eigen::Vector3d& dir, double& t,
                        Eigen::Vector3d& normal) {
  const RayHit<double> h = intersect(s, Eigen::Vector3d::Zero().eval(), dir);
  if (h.status != RayHitStatus::kHit) return false;
  t = h.mu;
  normal = s.gradient(t * dir);
  const double norm = normal.norm();
  if (!(norm > 0.0)) return false;
  normal /= norm;
  if (normal.dot(dir) > 0.0) normal = -normal;
  return true;
}

struct Shading {
  const RenderOptions& o;
  const cv::Mat& texture;  // CV_32F or empty
  const Pose<double>& pose;

  double albedo(const Eigen::Vector3d& P_c) const {
    if (texture.empty()) return o.albedo;
    const Eigen::Vector3d Pw = pose.transform(P_c);
    const TexelCell t = texel_cell(texture, o.texture_scale, Pw.x(), Pw.y());
    const double ax = t.ax, ay = t.ay;
    const int x0 = t.x0, x1 = t.x1;
    const float* r0 = texture.ptr<float>(t.y0);
    const float* r1 = texture.ptr<float>(t.y1);
    return (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x1]);
  }
  double irradiance(const Eigen::Vector3d& normal) const {
    return o.ambient + o.light * std::max(0.0, normal.dot(o.light_direction));
  }
};

}  // namespace

void validate_render_options(const RenderOptions& o) {
  require(o.supersampling >= 1 && o.supersampling <= 8, "supersampling must be in 1..8");
  require(finite_positive(o.beam_radius), "beam_radius must be > 0");
  require(finite_non_negative(o.beam_divergence), "beam_divergence must be >= 0");
  require(finite_non_negative(o.laser_irradiance), "laser_irradiance must be >= 0");
  require(std::isfinite(o.albedo) && o.albedo >= 0.0 && o.albedo <= 1.0,
          "albedo must be in [0, 1]");
  require(o.texture.empty() || (o.texture.type() == CV_8UC1 && o.texture.rows > 0),
          "texture must be CV_8UC1");
  require(finite_positive(o.texture_scale), "texture_scale must be > 0");
  require(finite_non_negative(o.ambient), "ambient must be >= 0");
  require(finite_non_negative(o.light), "light must be >= 0");
  require(o.light_direction.allFinite() && o.light_direction.norm() > 0.0,
          "light_direction must be non-zero");
  require(finite_non_negative(o.exposure), "exposure must be >= 0");
  require(finite_non_negative(o.blur_sigma), "blur_sigma must be >= 0");
  require(finite_non_negative(o.read_noise), "read_noise must be >= 0");
  require(finite_non_negative(o.electrons_per_grey), "electrons_per_grey must be >= 0");
}

// What the image pass needs to draw one spot.
struct Renderer::SpotDraw {
  int laser = 0;
  Eigen::Vector2d center;      // px
  Eigen::Matrix2d precision;   // inverse image covariance (no blur), px^-2
  double peak_irradiance = 0;  // at the spot centre, before albedo
  Eigen::Vector3d P;           // spot, C
  double lit_radius = 0;       // subsample hits farther than this from P are not lit
  cv::Rect box;                // pixels to visit
};

Renderer::Renderer(const PinholeCamera<double>& camera, const RenderOptions& options)
    : camera_(camera), options_(options) {
  validate_render_options(options_);
  if (camera_.width < 1 || camera_.height < 1)
    throw std::invalid_argument("render: the camera has an empty image");
  if (!options_.lens_distortion) camera_.k1 = camera_.k2 = 0.0;
  options_.light_direction.normalize();
  if (!options_.texture.empty()) options_.texture.convertTo(texture_, CV_32F, 1.0 / 255.0);
  if (camera_.has_distortion()) {
    const int n = options_.supersampling;
    const int W = camera_.width * n, H = camera_.height * n;
    rays_.resize(std::size_t(W) * H * 2);
    for (int r = 0; r < H; ++r) {
      Eigen::Vector2d x((0.5 / n - camera_.u0) / camera_.fx,
                        ((r + 0.5) / n - camera_.v0) / camera_.fy);
      for (int c = 0; c < W; ++c) {
        x = undistort(camera_, Eigen::Vector2d((c + 0.5) / n, (r + 0.5) / n), x);
        rays_[(std::size_t(r) * W + c) * 2] = float(x.x());
        rays_[(std::size_t(r) * W + c) * 2 + 1] = float(x.y());
      }
    }
  }
}

std::vector<SpotTruth> Renderer::truth(const Pose<double>& pose,
                                       const Surface<double>& surface_world,
                                       const LaserSensor<double>& sensor) const {
  return truth_in_camera(pose, pulled_back(surface_world, pose), sensor, nullptr);
}

std::vector<SpotTruth> Renderer::truth_in_camera(const Pose<double>& pose,
                                                 const Surface<double>& surface_c,
                                                 const LaserSensor<double>& sensor,
                                                 std::vector<SpotDraw>* draws) const {
  std::vector<SpotTruth> out;
  const RenderOptions& o = options_;
  const Shading shading{o, texture_, pose};
  for (std::size_t k = 0; k < sensor.size(); ++k) {
    const Laser<double>& laser = sensor[k];
    const Spot<double> spot = cast_spot(laser, surface_c, camera_);
    SpotTruth t;
    t.status = spot.status;
    t.pixel = spot.pixel;
    if (spot.status == SpotStatus::kVisible || spot.status == SpotStatus::kOutsideImage) {
      const Eigen::Vector3d& P = spot.P;
      t.depth = P.z();
      t.border_margin = camera_.border_margin(spot.pixel);
      // Occlusion: the camera's ray to the spot.
      const Eigen::Vector3d dir(spot.x.x(), spot.x.y(), 1.0);
      const RayHit<double> h = intersect(surface_c, Eigen::Vector3d::Zero().eval(), dir);
      t.occluded = h.status == RayHitStatus::kHit && h.mu < P.z() * (1.0 - 1e-9);
      Eigen::Vector3d n = spot.normal;
      if (n.dot(laser.direction) > 0.0) n = -n;  // faces the incoming beam
      const double cos_inc = std::min(1.0, -n.dot(laser.direction));
      t.incidence_deg = std::acos(cos_inc) / kDegToRad;
      const double w =
          std::sqrt(o.beam_radius * o.beam_radius + std::pow(o.beam_divergence * spot.mu, 2));
      t.beam_radius = w;
      // Footprint on the tangent plane: sigma / cos along e1 (incidence direction), sigma along e2.
      const double sigma = 0.5 * w;
      Eigen::Vector3d e1 = laser.direction - laser.direction.dot(n) * n;
      if (e1.norm() < 1e-12) e1 = n.unitOrthogonal();
      e1.normalize();
      const Eigen::Vector3d e2 = n.cross(e1);
      const Eigen::Matrix3d S =
          std::pow(sigma / cos_inc, 2) * e1 * e1.transpose() + sigma * sigma * e2 * e2.transpose();
      Eigen::Matrix<double, 2, 3> dxdP;
      dxdP << 1.0 / P.z(), 0.0, -P.x() / (P.z() * P.z()), 0.0, 1.0 / P.z(),
          -P.y() / (P.z() * P.z());
      const Eigen::Matrix<double, 2, 3> J = camera_.pixel_jacobian(spot.x) * dxdP;
      const Eigen::Matrix2d C = J * S * J.transpose();
      const double b2 = o.blur_sigma * o.blur_sigma;
      t.covariance = C + b2 * Eigen::Matrix2d::Identity();
      const double irr = o.laser_irradiance * cos_inc * std::pow(o.beam_radius / w, 2);
      // Peak of the blurred continuous footprint (albedo applied by the caller).
      const double albedo = shading.albedo(P);
      t.peak = o.exposure * albedo * irr * std::sqrt(C.determinant() / t.covariance.determinant());
      Eigen::Vector3d n_cam = spot.normal;
      if (n_cam.dot(P) > 0.0) n_cam = -n_cam;
      t.background = o.exposure * albedo * shading.irradiance(n_cam);
      // Pixels to visit: 5 sigma of the footprint (6 for the exact beam profile).
      const double reach = o.spot_shape == SpotShape::kBeamProfile ? 6.0 : 5.0;
      const double hx = reach * std::sqrt(C(0, 0)) + 1.0, hy = reach * std::sqrt(C(1, 1)) + 1.0;
      if (!(t.border_margin > -(hx + hy)) || !(hx + hy < 1e4)) {  // far outside, or degenerate
        t.visible = false;
        out.push_back(t);
        continue;
      }
      const cv::Rect box(
          cv::Point(int(std::floor(spot.pixel.x() - hx)), int(std::floor(spot.pixel.y() - hy))),
          cv::Point(int(std::ceil(spot.pixel.x() + hx)) + 1,
                    int(std::ceil(spot.pixel.y() + hy)) + 1));
      const cv::Rect clipped = box & cv::Rect(0, 0, camera_.width, camera_.height);
      t.drawn = !t.occluded && clipped.area() > 0 && irr > 0.0 && C.determinant() > 0.0;
      if (t.drawn && draws) {
        SpotDraw d;
        d.laser = int(k);
        d.center = spot.pixel;
        d.precision = C.inverse();
        d.peak_irradiance = irr;
        d.P = P;
        d.lit_radius = 8.0 * w / cos_inc;
        d.box = clipped;
        draws->push_back(d);
      }
    }
    t.visible = t.status == SpotStatus::kVisible && !t.occluded;
    out.push_back(t);
  }
  return out;
}

namespace {

// Radiance pass over the whole image, templated on the concrete surface type.
template <class SurfaceT, class RayFn>
void shade_background(const SurfaceT& surface, const Shading& shading, int W, int H, int n,
                      RayFn ray, cv::Mat& radiance) {
  const double inv = 1.0 / (n * n);
  // A plane seen from one side: every hit has the same facing normal, hence (without texture)
  // the same radiance.
  bool uniform = false;
  double uniform_value = 0.0;
  if constexpr (std::is_same_v<SurfaceT, Plane<double>>) {
    uniform = shading.texture.empty();
    const Eigen::Vector3d facing = surface.d > 0.0 ? surface.n : Eigen::Vector3d(-surface.n);
    uniform_value = shading.o.albedo * shading.irradiance(facing) * inv;
  }
  for (int j = 0; j < H; ++j) {
    float* row = radiance.ptr<float>(j);
    for (int i = 0; i < W; ++i) {
      double acc = 0.0;
      for (int b = 0; b < n; ++b)
        for (int a = 0; a < n; ++a) {
          const Eigen::Vector3d dir = ray(i * n + a, j * n + b);
          if constexpr (std::is_same_v<SurfaceT, Plane<double>>) {
            if (uniform) {  // hit_surface() without the normal
              const double nu = surface.n.dot(dir);
              acc += (std::abs(nu) >= kParallelTolerance && -surface.d / nu > 0.0) ? uniform_value
                                                                                   : 0.0;
              continue;
            }
          }
          double t;
          Eigen::Vector3d normal;
          if (!hit_surface(surface, dir, t, normal)) continue;
          acc += shading.albedo(t * dir) * shading.irradiance(normal) * inv;
        }
      row[i] = float(acc);
    }
  }
}

}  // namespace

RenderedFrame Renderer::render(const Pose<double>& pose, const Surface<double>& surface_world,
                               const LaserSensor<double>& sensor, std::uint64_t frame_index) const {
  const RenderOptions& o = options_;
  const int W = camera_.width, H = camera_.height, n = o.supersampling;
  const Surface<double> surface_c = pulled_back(surface_world, pose);
  const Shading shading{o, texture_, pose};

  RenderedFrame frame;
  std::vector<SpotDraw> draws;
  frame.truth = truth_in_camera(pose, surface_c, sensor, &draws);
  // Subsample rays.
  const int Ws = W * n;
  const float* table = rays_.empty() ? nullptr : rays_.data();
  std::vector<double> xs, ys;  // without distortion the rays are separable
  if (!table) {
    for (int c = 0; c < W * n; ++c) xs.push_back(((c + 0.5) / n - camera_.u0) / camera_.fx);
    for (int r = 0; r < H * n; ++r) ys.push_back(((r + 0.5) / n - camera_.v0) / camera_.fy);
  }
  auto ray = [&](int c, int r) -> Eigen::Vector3d {
    if (table) {
      const float* p = table + (std::size_t(r) * Ws + c) * 2;
      return {double(p[0]), double(p[1]), 1.0};
    }
    return {xs[c], ys[r], 1.0};
  };

  cv::Mat radiance(H, W, CV_32F);
  std::visit([&](const auto& s) { shade_background(s, shading, W, H, n, ray, radiance); },
             surface_c);

  // Spots.
  const double inv = 1.0 / (n * n);
  for (const SpotDraw& d : draws) {
    const Laser<double>& laser = sensor[d.laser];
    const double w0 = o.beam_radius;
    for (int j = d.box.y; j < d.box.y + d.box.height; ++j) {
      float* row = radiance.ptr<float>(j);
      for (int i = d.box.x; i < d.box.x + d.box.width; ++i) {
        double acc = 0.0;
        for (int b = 0; b < n; ++b)
          for (int a = 0; a < n; ++a) {
            const Eigen::Vector3d dir = ray(i * n + a, j * n + b);
            double t;
            Eigen::Vector3d normal;
            const bool hit = std::visit(
                [&](const auto& s) { return hit_surface(s, dir, t, normal); }, surface_c);
            if (!hit) continue;
            const Eigen::Vector3d Ps = t * dir;
            if ((Ps - d.P).squaredNorm() > d.lit_radius * d.lit_radius) continue;
            double e;
            if (o.spot_shape == SpotShape::kImageGaussian) {
              const Eigen::Vector2d q((i * n + a + 0.5) / n - d.center.x(),
                                      (j * n + b + 0.5) / n - d.center.y());
              e = d.peak_irradiance * std::exp(-0.5 * q.dot(d.precision * q));
            } else {
              const Eigen::Vector3d r = Ps - laser.origin;
              const double mu = r.dot(laser.direction);
              const double d2 = r.squaredNorm() - mu * mu;
              const double w2 = w0 * w0 + std::pow(o.beam_divergence * mu, 2);
              const double cos_inc = std::abs(normal.dot(laser.direction));
              e = o.laser_irradiance * cos_inc * (w0 * w0 / w2) * std::exp(-2.0 * d2 / w2);
            }
            acc += shading.albedo(Ps) * e * inv;
          }
        row[i] += float(acc);
      }
    }
  }

  if (o.blur_sigma > 0.0) {
    const int k = 2 * int(std::ceil(4.0 * o.blur_sigma)) + 1;
    cv::GaussianBlur(radiance, radiance, cv::Size(k, k), o.blur_sigma, o.blur_sigma,
                     cv::BORDER_REPLICATE);
  }

  // Exposure, noise, quantisation.
  frame.image = expose_with_noise(radiance, o.exposure, o.read_noise, o.electrons_per_grey, o.seed,
                                  frame_index);
  return frame;
}

RenderedFrame render_frame(const ServoSystem& system, const Pose<double>& pose,
                           const RenderOptions& options, std::uint64_t frame_index) {
  const Renderer renderer(system.true_camera, options);
  return renderer.render(pose, system.surface_world, system.true_sensor, frame_index);
}

std::string encode_png(const cv::Mat& image, const std::string& context) {
  std::vector<unsigned char> buffer;
  if (!cv::imencode(".png", image, buffer)) throw OutputError(context + ": PNG encoding failed");
  return std::string(buffer.begin(), buffer.end());
}

}  // namespace slvs::inline vision
