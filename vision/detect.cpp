#include <slvs/model/enum_names.hpp>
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

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("detector options: " + message);
}

double segment_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                        const Eigen::Vector2d& p) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

}  // namespace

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

}  // namespace slvs::inline vision
