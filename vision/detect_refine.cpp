// SpotDetector::refine (detect.hpp): a blob's sub-pixel centre, its covariance and its
// saturation.
#include <slvs/vision/detect.hpp>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace slvs::inline vision {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

void SpotDetector::refine(const cv::Mat& image, Blob& b) const {
  b.refined = true;
  const int pad = std::max(options_.pad, (std::max(b.box.width, b.box.height) + 1) / 2);
  const cv::Rect roi =
      cv::Rect(b.box.x - pad, b.box.y - pad, b.box.width + 2 * pad, b.box.height + 2 * pad) &
      cv::Rect(0, 0, image.cols, image.rows);
  const int n = roi.area();
  const Eigen::Vector2d c0(roi.x + 0.5 * roi.width, roi.y + 0.5 * roi.height);
  // Ring: the ROI's outermost pixels, robust plane fit (two passes, 3-sigma rejection).
  std::vector<Eigen::Vector3d> ring;  // (x - c0x, y - c0y, grey)
  ring.reserve(2 * (roi.width + roi.height));
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    const unsigned char* p = image.ptr<unsigned char>(y);
    const bool full_row = y == roi.y || y == roi.y + roi.height - 1;
    const int step = full_row ? 1 : std::max(1, roi.width - 1);
    for (int x = roi.x; x < roi.x + roi.width; x += step)
      ring.emplace_back(x + 0.5 - c0.x(), y + 0.5 - c0.y(), p[x]);
  }
  Eigen::Vector3d plane(b.background, 0.0, 0.0);
  std::vector<char> keep(ring.size(), 1);
  for (int pass = 0; pass < 2; ++pass) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    int used = 0;
    for (std::size_t i = 0; i < ring.size(); ++i) {
      if (!keep[i]) continue;
      const Eigen::Vector3d f(1.0, ring[i].x(), ring[i].y());
      A += f * f.transpose();
      g += f * ring[i].z();
      ++used;
    }
    if (used >= 8 && std::abs(A.determinant()) > 1e-9) {
      plane = A.ldlt().solve(g);
    } else if (used > 0) {
      plane = Eigen::Vector3d(g(0) / used, 0.0, 0.0);
    }
    if (pass == 1) break;
    double ss = 0.0;
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const double r = ring[i].z() - plane.dot(Eigen::Vector3d(1.0, ring[i].x(), ring[i].y()));
      ss += r * r;
    }
    const double s = std::sqrt(ss / std::max<std::size_t>(1, ring.size()));
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const double r = ring[i].z() - plane.dot(Eigen::Vector3d(1.0, ring[i].x(), ring[i].y()));
      keep[i] = std::abs(r) <= 3.0 * s + 0.5;
    }
  }
  b.background =
      plane(0) + plane(1) * (b.centroid.x() - c0.x()) + plane(2) * (b.centroid.y() - c0.y());

  // Background-subtracted values.
  struct Px {
    double x, y, r;
    bool saturated;
  };
  std::vector<Px> px;
  px.reserve(n);
  double sw = 0.0, sx = 0.0, sy = 0.0, peak = 0.0;
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    const unsigned char* p = image.ptr<unsigned char>(y);
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const double X = x + 0.5, Y = y + 0.5;
      const double r = p[x] - (plane(0) + plane(1) * (X - c0.x()) + plane(2) * (Y - c0.y()));
      px.push_back({X, Y, r, p[x] >= options_.saturation_level});
      sw += r, sx += r * X, sy += r * Y;
      peak = std::max(peak, r);
    }
  }
  b.flux = sw;
  b.peak = peak;
  b.moments_pixel = sw > 0.0 ? Eigen::Vector2d(sx / sw, sy / sw) : b.centroid;
  if (!b.moments_pixel.allFinite() ||
      !roi.contains(cv::Point(int(b.moments_pixel.x()), int(b.moments_pixel.y()))))
    b.moments_pixel = b.centroid;
  // Shape from the pixels above a quarter of the peak (positive weights).
  {
    double w = 0.0;
    Eigen::Matrix2d M = Eigen::Matrix2d::Zero();
    for (const Px& q : px) {
      if (q.r <= 0.25 * peak) continue;
      const Eigen::Vector2d d(q.x - b.moments_pixel.x(), q.y - b.moments_pixel.y());
      M += q.r * d * d.transpose();
      w += q.r;
    }
    b.covariance =
        w > 0.0 ? Eigen::Matrix2d(M / w) : Eigen::Matrix2d(0.25 * Eigen::Matrix2d::Identity());
  }
  b.pixel = b.moments_pixel;
  if (options_.centroid == CentroidMethod::kMoments) return;

  // Levenberg-Marquardt on m = B0 + A exp(-q'Pq/2), q = (x, y) - c, parameters
  // (cx, cy, A, P11, P12, P22, B0). Saturated pixels carry no information on the shape.
  using Vec7 = Eigen::Matrix<double, 7, 1>;
  using Mat7 = Eigen::Matrix<double, 7, 7>;
  Eigen::Matrix2d S0 = 1.5 * b.covariance + 0.15 * Eigen::Matrix2d::Identity();
  const Eigen::Matrix2d P0 = S0.inverse();
  Vec7 th;
  th << b.moments_pixel.x(), b.moments_pixel.y(), std::max(peak, 1.0), P0(0, 0), P0(0, 1), P0(1, 1),
      0.0;
  auto cost = [&](const Vec7& t, Mat7* H, Vec7* g) {
    double c = 0.0;
    double h[7][7] = {}, gg[7] = {};  // local accumulators (no aliasing: vectorised)
    for (const Px& q : px) {
      if (q.saturated) continue;
      const double dx = q.x - t(0), dy = q.y - t(1);
      const double e = std::exp(-0.5 * (t(3) * dx * dx + 2.0 * t(4) * dx * dy + t(5) * dy * dy));
      const double ae = t(2) * e;
      const double res = q.r - (t(6) + ae);
      c += res * res;
      if (H) {
        const double j[7] = {ae * (t(3) * dx + t(4) * dy),
                             ae * (t(4) * dx + t(5) * dy),
                             e,
                             -0.5 * ae * dx * dx,
                             -ae * dx * dy,
                             -0.5 * ae * dy * dy,
                             1.0};
        for (int a = 0; a < 7; ++a) {
          for (int b2 = 0; b2 < 7; ++b2) h[a][b2] += j[a] * j[b2];
          gg[a] += j[a] * res;
        }
      }
    }
    if (H)
      for (int a = 0; a < 7; ++a) {
        (*g)(a) = gg[a];
        for (int b2 = 0; b2 < 7; ++b2) (*H)(a, b2) = h[a][b2];
      }
    return c;
  };
  Mat7 H;
  Vec7 g;
  double c = cost(th, &H, &g);
  double lambda = 1e-3;
  bool converged = false;
  for (int it = 0; it < 40 && !converged; ++it) {
    Mat7 Hd = H;
    for (int k = 0; k < 7; ++k) Hd(k, k) += lambda * std::max(H(k, k), 1e-12);
    const Vec7 step = Hd.ldlt().solve(g);
    if (!step.allFinite()) break;
    const Vec7 tn = th + step;
    const bool pd = tn(3) > 0.0 && tn(5) > 0.0 && tn(3) * tn(5) > tn(4) * tn(4) && tn(2) > 0.0;
    const double cn = pd ? cost(tn, nullptr, nullptr) : kInf;
    if (cn <= c) {
      th = tn;
      const bool small = step.head<2>().norm() < 1e-4 && (c - cn) <= 1e-6 * (c + 1.0);
      c = cost(th, &H, &g);
      lambda = std::max(lambda * 0.3, 1e-9);
      converged = small;
    } else {
      lambda *= 10.0;
      if (lambda > 1e8) {
        converged = step.head<2>().norm() < 1e-4;  // no further descent: at the minimum
        break;
      }
    }
  }
  const Eigen::Vector2d fitted(th(0), th(1));
  const Eigen::Matrix2d P{{th(3), th(4)}, {th(4), th(5)}};
  const bool sane =
      fitted.allFinite() && th(2) > 0.0 && P.determinant() > 0.0 &&
      (fitted - b.moments_pixel).norm() < 2.0 + 0.5 * std::sqrt(b.covariance.trace()) &&
      roi.contains(cv::Point(int(std::floor(fitted.x())), int(std::floor(fitted.y()))));
  if (!sane) return;
  int used = 0;
  for (const Px& q : px) used += !q.saturated;
  b.fit_converged = converged;
  b.fit_rms = std::sqrt(c / std::max(1, used));
  b.pixel = fitted;
  b.covariance = P.inverse();
  b.peak = th(2);
}

}  // namespace slvs::inline vision
