#include <slvs/sim/detect.hpp>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace slvs {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("detector options: " + message);
}

std::string px_text(const Eigen::Vector2d& p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.1f, %.1f)", p.x(), p.y());
  return buf;
}

std::string num_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

double segment_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                        const Eigen::Vector2d& p) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

}  // namespace

const char* to_string(DetectionStatus status) {
  switch (status) {
    case DetectionStatus::kOk:
      return "ok";
    case DetectionStatus::kMissing:
      return "missing";
    case DetectionStatus::kAmbiguous:
      return "ambiguous";
    case DetectionStatus::kCutByBorder:
      return "cut_by_border";
    case DetectionStatus::kSaturated:
      return "saturated";
  }
  return "unknown";
}

const char* to_string(BlobRejection reason) {
  switch (reason) {
    case BlobRejection::kTooSmall:
      return "too_small";
    case BlobRejection::kTooLarge:
      return "too_large";
    case BlobRejection::kOffEpipolar:
      return "off_epipolar";
    case BlobRejection::kUnassigned:
      return "unassigned";
    case BlobRejection::kAmbiguous:
      return "ambiguous";
    case BlobRejection::kOutsideTrack:
      return "outside_track";
  }
  return "unknown";
}

void validate_detector_options(const DetectorOptions& o) {
  require(std::isfinite(o.noise_sigma) && o.noise_sigma >= 0.0, "noise_sigma must be >= 0");
  require(std::isfinite(o.threshold_sigmas) && o.threshold_sigmas > 0.0,
          "threshold_sigmas must be > 0");
  require(std::isfinite(o.min_contrast) && o.min_contrast > 0.0, "min_contrast must be > 0");
  require(std::isfinite(o.clutter_factor) && o.clutter_factor >= 0.0,
          "clutter_factor must be >= 0");
  require(o.block >= 4 && o.block <= 256, "block must be in 4..256");
  require(o.min_area >= 1, "min_area must be >= 1");
  require(o.max_area >= o.min_area, "max_area must be >= min_area");
  require(o.pad >= 1 && o.pad <= 64, "pad must be in 1..64");
  require(o.opening >= 3 && o.opening <= 63 && o.opening % 2 == 1, "opening must be odd, in 3..63");
  require(std::isfinite(o.mu_min) && o.mu_min > 0.0, "mu_min must be > 0");
  require(std::isfinite(o.mu_max) && o.mu_max > o.mu_min, "mu_max must be > mu_min");
  require(std::isfinite(o.gate) && o.gate > 0.0, "gate must be > 0");
  require(!std::isnan(o.ambiguity_margin) && o.ambiguity_margin >= 0.0,
          "ambiguity_margin must be >= 0");
  require(std::isfinite(o.track_radius) && o.track_radius > 0.0, "track_radius must be > 0");
  require(o.saturation_level >= 1 && o.saturation_level <= 255,
          "saturation_level must be in 1..255");
}

double EpipolarSegment::distance(const Eigen::Vector2d& px) const {
  if (polyline.empty()) return kInf;
  if (polyline.size() == 1) return (polyline[0] - px).norm();
  double d = kInf;
  for (std::size_t i = 1; i < polyline.size(); ++i)
    d = std::min(d, segment_distance(polyline[i - 1], polyline[i], px));
  return d;
}

std::vector<EpipolarSegment> epipolar_segments(const PinholeCamera<double>& camera,
                                               const LaserSensor<double>& sensor, double mu_min,
                                               double mu_max, int samples) {
  std::vector<EpipolarSegment> out;
  samples = std::max(samples, 2);
  for (const auto& laser : sensor) {
    EpipolarSegment seg;
    // Uniform in 1/mu: the image point moves uniformly in 1/depth along the line.
    for (int i = 0; i < samples; ++i) {
      const double s = double(i) / (samples - 1);
      const double inv = (1.0 - s) / mu_min + s / mu_max;
      const Eigen::Vector3d P = laser.origin + laser.direction / inv;
      if (!(P.z() > 1e-9)) continue;
      seg.polyline.push_back(camera.pixel(Eigen::Vector2d(P.x() / P.z(), P.y() / P.z())));
    }
    out.push_back(std::move(seg));
  }
  return out;
}

bool DetectionResult::usable(bool accept_saturated) const {
  for (const auto& l : lasers) {
    if (l.status == DetectionStatus::kOk) continue;
    if (accept_saturated && l.status == DetectionStatus::kSaturated) continue;
    return false;
  }
  return !lasers.empty();
}

std::string DetectionResult::failure(bool accept_saturated) const {
  if (lasers.empty()) return "no lasers";
  for (std::size_t k = 0; k < lasers.size(); ++k) {
    const auto& l = lasers[k];
    if (l.status == DetectionStatus::kOk) continue;
    if (accept_saturated && l.status == DetectionStatus::kSaturated) continue;
    return "laser " + std::to_string(k + 1) + " " + to_string(l.status) +
           (l.detail.empty() ? "" : ": " + l.detail);
  }
  return "";
}

SpotDetector::SpotDetector(const PinholeCamera<double>& model_camera,
                           const LaserSensor<double>& model_sensor, const DetectorOptions& options)
    : camera_(model_camera), sensor_(model_sensor), options_(options) {
  validate_detector_options(options_);
  if (camera_.width < 1 || camera_.height < 1)
    throw std::invalid_argument("detector: the camera has an empty image");
  if (sensor_.empty()) throw std::invalid_argument("detector: no lasers");
  segments_ = epipolar_segments(camera_, sensor_, options_.mu_min, options_.mu_max);
}

// Robust noise: interpolated median of |I(x+1) - I(x)| on every 16th row, sigma = med / 0.6745 /
// 2^.5.
double SpotDetector::estimate_noise(const cv::Mat& image) const {
  unsigned hist[256] = {0};
  unsigned long n = 0;
  for (int y = 8; y < image.rows; y += 16) {
    const unsigned char* p = image.ptr<unsigned char>(y);
    for (int x = 0; x + 1 < image.cols; ++x) ++hist[std::abs(int(p[x + 1]) - int(p[x]))];
    n += image.cols - 1;
  }
  if (n == 0) return 0.0;
  const double half = 0.5 * double(n);
  double cum = 0.0;
  for (int k = 0; k < 256; ++k) {
    if (cum + hist[k] >= half) {
      // Bin k stands for |d| in [k - 1/2, k + 1/2) (bin 0: [0, 1/2)).
      const double lo = k == 0 ? 0.0 : k - 0.5, width = k == 0 ? 0.5 : 1.0;
      const double med = lo + width * (half - cum) / std::max(1.0, double(hist[k]));
      return med / 0.6744897501960817 / std::sqrt(2.0);
    }
    cum += hist[k];
  }
  return 0.0;
}

double SpotDetector::find_blobs(const cv::Mat& image, double threshold, std::vector<Blob>& blobs) {
  const int W = image.cols, H = image.rows, B = options_.block;
  const int nbx = (W + B - 1) / B, nby = (H + B - 1) / B;
  std::vector<unsigned> sums(std::size_t(nbx) * nby, 0u);
  tile_max_.assign(std::size_t(nbx) * nby, 0);
  // Per band of B rows: column sums and maxima (contiguous, vectorised), then per tile.
  std::vector<unsigned short> col_sum(W);
  std::vector<unsigned char> col_max(W);
  for (int by = 0; by < nby; ++by) {
    std::fill(col_sum.begin(), col_sum.end(), 0);
    std::fill(col_max.begin(), col_max.end(), 0);
    unsigned short* cs = col_sum.data();
    unsigned char* cm = col_max.data();
    for (int y = by * B; y < std::min(H, (by + 1) * B); ++y) {
      const unsigned char* p = image.ptr<unsigned char>(y);
      for (int x = 0; x < W; ++x) {
        cs[x] = static_cast<unsigned short>(cs[x] + p[x]);  // <= 256 rows x 255 < 65536
        cm[x] = std::max(cm[x], p[x]);
      }
    }
    unsigned* srow = sums.data() + std::size_t(by) * nbx;
    unsigned char* mrow = tile_max_.data() + std::size_t(by) * nbx;
    for (int bx = 0; bx < nbx; ++bx) {
      unsigned s = 0;
      unsigned char m = 0;
      for (int x = bx * B; x < std::min(W, (bx + 1) * B); ++x) s += cs[x], m = std::max(m, cm[x]);
      srow[bx] = s;
      mrow[bx] = m;
    }
  }
  tile_mean_.resize(sums.size());
  for (int by = 0; by < nby; ++by)
    for (int bx = 0; bx < nbx; ++bx) {
      const int cw = std::min(W, (bx + 1) * B) - bx * B, ch = std::min(H, (by + 1) * B) - by * B;
      tile_mean_[std::size_t(by) * nbx + bx] = double(sums[std::size_t(by) * nbx + bx]) / (cw * ch);
    }
  tile_bg_.resize(sums.size());
  tile_flag_.assign(sums.size(), 0);
  std::vector<double> contrast(sums.size());
  for (int by = 0; by < nby; ++by)
    for (int bx = 0; bx < nbx; ++bx) {
      double m = kInf;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int X = bx + dx, Y = by + dy;
          if (X < 0 || Y < 0 || X >= nbx || Y >= nby) continue;
          m = std::min(m, tile_mean_[std::size_t(Y) * nbx + X]);
        }
      const std::size_t i = std::size_t(by) * nbx + bx;
      tile_bg_[i] = m;
      contrast[i] = tile_max_[i] - tile_mean_[i];
    }
  // Clutter: the median peak contrast of a tile (texture, speckle) raises T.
  if (options_.clutter_factor > 0.0 && !contrast.empty()) {
    std::nth_element(contrast.begin(), contrast.begin() + long(contrast.size() / 2),
                     contrast.end());
    threshold = std::max(threshold, options_.clutter_factor * contrast[contrast.size() / 2]);
  }
  for (std::size_t i = 0; i < tile_bg_.size(); ++i)
    if (tile_max_[i] > tile_bg_[i] + threshold) tile_flag_[i] = 1;
  // Groups of candidate tiles (8-connected after a one-tile dilation) -> pixel rectangles.
  std::vector<unsigned char> grown(tile_flag_.size(), 0);
  for (int by = 0; by < nby; ++by)
    for (int bx = 0; bx < nbx; ++bx) {
      if (!tile_flag_[std::size_t(by) * nbx + bx]) continue;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int X = bx + dx, Y = by + dy;
          if (X >= 0 && Y >= 0 && X < nbx && Y < nby) grown[std::size_t(Y) * nbx + X] = 1;
        }
    }
  std::vector<cv::Rect> rects;
  std::vector<int> stack;
  for (int start = 0; start < int(grown.size()); ++start) {
    if (grown[start] != 1) continue;
    int x0 = nbx, y0 = nby, x1 = -1, y1 = -1;
    stack.assign(1, start);
    grown[start] = 2;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const int bx = i % nbx, by = i / nbx;
      x0 = std::min(x0, bx), x1 = std::max(x1, bx), y0 = std::min(y0, by), y1 = std::max(y1, by);
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int X = bx + dx, Y = by + dy;
          if (X < 0 || Y < 0 || X >= nbx || Y >= nby) continue;
          const int j = Y * nbx + X;
          if (grown[j] == 1) grown[j] = 2, stack.push_back(j);
        }
    }
    rects.push_back(cv::Rect(cv::Point(x0 * B, y0 * B),
                             cv::Point(std::min(W, (x1 + 1) * B), std::min(H, (y1 + 1) * B))));
  }
  // Bounding rectangles of different groups may overlap: merge them.
  for (bool merged = true; merged;) {
    merged = false;
    for (std::size_t a = 0; a < rects.size() && !merged; ++a)
      for (std::size_t b = a + 1; b < rects.size() && !merged; ++b)
        if ((rects[a] & rects[b]).area() > 0) {
          rects[a] |= rects[b];
          rects.erase(rects.begin() + long(b));
          merged = true;
        }
  }

  // Inside each rectangle: top-hat (image minus its morphological opening, which removes bright
  // features narrower than the element and follows edges and shading) above T.
  const int kr = options_.opening / 2;
  if (kernel_.empty())
    kernel_ =
        cv::getStructuringElement(cv::MORPH_RECT, cv::Size(options_.opening, options_.opening));
  for (const cv::Rect& r : rects) {
    const cv::Rect padded =
        cv::Rect(r.x - kr, r.y - kr, r.width + 2 * kr, r.height + 2 * kr) & cv::Rect(0, 0, W, H);
    const cv::Mat src = image(padded);
    cv::morphologyEx(src, opened_, cv::MORPH_OPEN, kernel_);
    cv::subtract(src, opened_, opened_);
    cv::threshold(opened_(cv::Rect(r.x - padded.x, r.y - padded.y, r.width, r.height)), binary_,
                  threshold, 255, cv::THRESH_BINARY);
    const int count =
        cv::connectedComponentsWithStats(binary_, labels_, stats_, centroids_, 8, CV_32S);
    for (int l = 1; l < count; ++l) {
      Blob b;
      const int* st = stats_.ptr<int>(l);
      b.box = cv::Rect(r.x + st[cv::CC_STAT_LEFT], r.y + st[cv::CC_STAT_TOP], st[cv::CC_STAT_WIDTH],
                       st[cv::CC_STAT_HEIGHT]);
      b.area = st[cv::CC_STAT_AREA];
      const double* c = centroids_.ptr<double>(l);
      b.centroid = Eigen::Vector2d(r.x + c[0] + 0.5, r.y + c[1] + 0.5);
      b.touches_border =
          b.box.x == 0 || b.box.y == 0 || b.box.x + b.box.width == W || b.box.y + b.box.height == H;
      const double bg = tile_bg_[std::size_t(b.box.y / B) * nbx + b.box.x / B];
      if (b.area <= options_.max_area) {
        int peak = 0;
        for (int y = 0; y < b.box.height; ++y) {
          const int* lab = labels_.ptr<int>(b.box.y - r.y + y) + (b.box.x - r.x);
          const unsigned char* p = image.ptr<unsigned char>(b.box.y + y) + b.box.x;
          for (int x = 0; x < b.box.width; ++x) {
            if (lab[x] != l) continue;
            peak = std::max(peak, int(p[x]));
            if (p[x] >= options_.saturation_level) ++b.saturated_pixels;
          }
        }
        b.peak = peak - bg;
      }
      b.background = bg;
      blobs.push_back(b);
    }
  }
  return threshold;
}

// Sub-pixel position over the padded ROI: background plane on the outer ring, grey-weighted
// centroid, then (kGaussianFit) Levenberg-Marquardt on an elliptical Gaussian + constant.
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

void SpotDetector::associate(const std::vector<Blob>& blobs, const DetectionResult* track,
                             DetectionResult& out) const {
  const int K = int(sensor_.size()), J = int(blobs.size());
  const DetectorOptions& o = options_;
  out.lasers.assign(K, LaserDetection{});
  out.rejected.clear();
  std::vector<std::vector<int>> cand(K);
  std::vector<double> dist(std::size_t(K) * J, kInf);
  std::vector<char> eligible(J, 0);
  for (int j = 0; j < J; ++j) {
    const Blob& b = blobs[j];
    int nearest = -1;
    double dn = kInf;
    for (int k = 0; k < K; ++k) {
      const double d = segments_[k].distance(b.centroid);
      dist[std::size_t(k) * J + j] = d;
      if (d < dn) dn = d, nearest = k;
    }
    if (b.area < o.min_area || b.area > o.max_area) {
      out.rejected.push_back(
          {b, b.area < o.min_area ? BlobRejection::kTooSmall : BlobRejection::kTooLarge, nearest,
           dn});
      continue;
    }
    bool in_gate = false, in_track = track == nullptr;
    for (int k = 0; k < K; ++k) {
      if (dist[std::size_t(k) * J + j] > o.gate) continue;
      in_gate = true;
      if (track && (b.centroid - *track->lasers[k].pixel).norm() > o.track_radius) continue;
      in_track = true;
      cand[k].push_back(j);
    }
    if (!in_gate)
      out.rejected.push_back({b, BlobRejection::kOffEpipolar, nearest, dn});
    else if (!in_track)
      out.rejected.push_back({b, BlobRejection::kOutsideTrack, nearest, dn});
    else
      eligible[j] = 1;
  }

  // Maximum matchings (at most one blob per laser, one laser per blob), by enumeration.
  double combos = 1.0;
  for (int k = 0; k < K; ++k) combos *= double(cand[k].size() + 1);
  std::vector<int> best(K, -1);
  std::vector<char> ambiguous(K, 0);
  if (combos > 2e5) {  // pathological: everything with more than one option is ambiguous
    for (int k = 0; k < K; ++k) {
      if (cand[k].size() == 1) best[k] = cand[k][0];
      if (cand[k].size() > 1) ambiguous[k] = 1;
    }
  } else {
    std::vector<int> cur(K, -1);
    std::vector<char> used(J, 0);
    int best_count = -1;
    double best_cost = kInf;
    // Pass 0 finds the best matching, pass 1 marks lasers that an admissible alternative changes.
    for (int pass = 0; pass < 2; ++pass) {
      auto visit = [&](auto&& self, int k, int count, double cost) -> void {
        if (k == K) {
          if (pass == 0) {
            if (count > best_count || (count == best_count && cost < best_cost))
              best_count = count, best_cost = cost, best = cur;
          } else if (count == best_count && cost <= best_cost + o.ambiguity_margin) {
            for (int q = 0; q < K; ++q)
              if (cur[q] != best[q]) ambiguous[q] = 1;
          }
          return;
        }
        for (int j : cand[k]) {
          if (used[j]) continue;
          used[j] = 1, cur[k] = j;
          self(self, k + 1, count + 1, cost + dist[std::size_t(k) * J + j]);
          used[j] = 0, cur[k] = -1;
        }
        self(self, k + 1, count, cost);
      };
      visit(visit, 0, 0, 0.0);
    }
  }

  std::vector<char> assigned(J, 0);
  for (int k = 0; k < K; ++k) {
    LaserDetection& d = out.lasers[k];
    d.candidates = int(cand[k].size());
    d.epipolar_distance = kNaN;
    if (ambiguous[k]) {
      d.status = DetectionStatus::kAmbiguous;
      d.detail = std::to_string(cand[k].size()) + " blob" + (cand[k].size() == 1 ? "" : "s") +
                 " within " + num_text(o.gate) + " px of its epipolar segment";
      for (std::size_t i = 0; i < cand[k].size(); ++i) {
        const int j = cand[k][i];
        d.detail += std::string(i == 0 ? ": " : ", ") + px_text(blobs[j].centroid) + " at " +
                    num_text(dist[std::size_t(k) * J + j]) + " px";
      }
      if (cand[k].size() == 1) d.detail += ", also a candidate of another laser";
      continue;
    }
    if (best[k] < 0) {
      d.status = DetectionStatus::kMissing;
      d.detail = cand[k].empty()
                     ? "no blob within " + num_text(o.gate) + " px of its epipolar segment"
                     : "its only candidate belongs to another laser";
      continue;
    }
    const Blob& b = blobs[best[k]];
    assigned[best[k]] = 1;
    d.blob = b;
    d.pixel = b.centroid;
    d.epipolar_distance = dist[std::size_t(k) * J + best[k]];
    if (b.touches_border) {
      d.status = DetectionStatus::kCutByBorder;
      d.detail = "blob at " + px_text(b.centroid) + " touches the image border";
    } else if (b.saturated_pixels > 0) {
      d.status = DetectionStatus::kSaturated;
      d.detail = std::to_string(b.saturated_pixels) + " saturated pixel" +
                 (b.saturated_pixels == 1 ? "" : "s") + " at " + px_text(b.centroid);
    } else {
      d.status = DetectionStatus::kOk;
    }
  }
  for (int j = 0; j < J; ++j) {
    if (!eligible[j] || assigned[j]) continue;
    int nearest = -1;
    double dn = kInf;
    bool of_ambiguous = false;
    for (int k = 0; k < K; ++k) {
      const double d = dist[std::size_t(k) * J + j];
      if (d < dn) dn = d, nearest = k;
      if (ambiguous[k] && std::find(cand[k].begin(), cand[k].end(), j) != cand[k].end())
        of_ambiguous = true;
    }
    out.rejected.push_back({blobs[j],
                            of_ambiguous ? BlobRejection::kAmbiguous : BlobRejection::kUnassigned,
                            nearest, dn});
  }
}

DetectionResult SpotDetector::detect(const cv::Mat& image, const DetectionResult* previous,
                                     bool reacquire) {
  if (image.type() != CV_8UC1 || image.cols != camera_.width || image.rows != camera_.height)
    throw std::invalid_argument("detector: the image must be CV_8UC1 of " +
                                std::to_string(camera_.width) + " x " +
                                std::to_string(camera_.height) + " pixels");
  DetectionResult out;
  out.noise_sigma = options_.noise_sigma > 0.0 ? options_.noise_sigma : estimate_noise(image);
  out.threshold = std::max(options_.min_contrast, options_.threshold_sigmas * out.noise_sigma);
  std::vector<Blob> blobs;
  out.threshold = find_blobs(image, out.threshold, blobs);
  out.blobs = int(blobs.size());

  bool track = previous && previous->lasers.size() == sensor_.size();
  if (track)
    for (const auto& l : previous->lasers) track = track && l.pixel.has_value();
  if (track) {
    associate(blobs, previous, out);
    out.tracked = true;
    for (const auto& l : out.lasers)
      if (l.status == DetectionStatus::kMissing && reacquire) out.tracked = false;
  }
  if (!out.tracked) associate(blobs, nullptr, out);

  for (auto& l : out.lasers) {
    if (!l.blob) continue;
    refine(image, *l.blob);
    l.pixel = l.blob->pixel;
    l.epipolar_distance = segments_[&l - out.lasers.data()].distance(l.blob->pixel);
  }
  return out;
}

cv::Mat draw_detections(const cv::Mat& image, const std::vector<EpipolarSegment>& segments,
                        const DetectionResult& detection, const std::vector<Eigen::Vector2d>* truth,
                        int scale) {
  if (image.type() != CV_8UC1) throw std::invalid_argument("draw_detections: needs CV_8UC1");
  scale = std::clamp(scale, 1, 8);
  cv::Mat grey, out;
  cv::resize(image, grey, cv::Size(), scale, scale, cv::INTER_NEAREST);
  cv::cvtColor(grey, out, cv::COLOR_GRAY2BGR);
  constexpr int kShift = 4;
  const double f = double(1 << kShift);
  // Continuous pixel coordinate u (pixel i covers [i, i+1)) -> upscaled, OpenCV centre convention.
  auto pt = [&](const Eigen::Vector2d& p) {
    return cv::Point(int(std::lround((p.x() * scale - 0.5) * f)),
                     int(std::lround((p.y() * scale - 0.5) * f)));
  };
  const cv::Scalar seg_color(120, 120, 0);
  for (const auto& s : segments)
    for (std::size_t i = 1; i < s.polyline.size(); ++i)
      cv::line(out, pt(s.polyline[i - 1]), pt(s.polyline[i]), seg_color, 1, cv::LINE_AA, kShift);
  for (const auto& r : detection.rejected) {
    const cv::Rect b = r.blob.box;
    cv::rectangle(out, cv::Rect(b.x * scale, b.y * scale, b.width * scale, b.height * scale),
                  cv::Scalar(0, 0, 255), 1);
    cv::putText(out, to_string(r.reason), cv::Point((b.x + b.width) * scale + 3, b.y * scale),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
  }
  if (truth)
    for (const auto& t : *truth) {
      const cv::Point c = pt(t);
      const int a = int(3 * f);
      cv::line(out, c - cv::Point(a, 0), c + cv::Point(a, 0), cv::Scalar(255, 128, 0), 1,
               cv::LINE_AA, kShift);
      cv::line(out, c - cv::Point(0, a), c + cv::Point(0, a), cv::Scalar(255, 128, 0), 1,
               cv::LINE_AA, kShift);
    }
  for (std::size_t k = 0; k < detection.lasers.size(); ++k) {
    const LaserDetection& d = detection.lasers[k];
    cv::Scalar color(0, 200, 0);
    if (d.status == DetectionStatus::kAmbiguous) color = cv::Scalar(0, 140, 255);
    if (d.status == DetectionStatus::kCutByBorder) color = cv::Scalar(255, 0, 255);
    if (d.status == DetectionStatus::kSaturated) color = cv::Scalar(0, 255, 255);
    if (d.status == DetectionStatus::kMissing) color = cv::Scalar(0, 0, 255);
    const std::string label = std::to_string(k + 1) + " " + to_string(d.status);
    Eigen::Vector2d anchor;
    if (d.pixel) {
      anchor = *d.pixel;
      cv::circle(out, pt(anchor), int(6 * scale * f / 2), color, 1, cv::LINE_AA, kShift);
    } else if (!segments[k].polyline.empty()) {
      anchor = segments[k].polyline.front();
    } else {
      continue;
    }
    cv::Point text(int(anchor.x() * scale) + 4 * scale, int(anchor.y() * scale) - 4 * scale);
    text.x = std::clamp(text.x, 0, out.cols - 90);
    text.y = std::clamp(text.y, 12, out.rows - 4);
    cv::putText(out, label, text, cv::FONT_HERSHEY_SIMPLEX, 0.45, color, 1, cv::LINE_AA);
  }
  return out;
}

}  // namespace slvs
