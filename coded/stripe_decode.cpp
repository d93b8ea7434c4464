// Scanline decoding of colour stripes: edges, dynamic-programming match, peaks (stripe_decode.hpp).
#include <slvs/coded/stripe_decode.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace slvs::inline coded {
namespace {

constexpr double kSkipObserved = 1.0;   // cost of an observed edge left unmatched
constexpr double kSkipProjected = 1.0;  // cost of a projected edge missed between two matches
constexpr double kMaxMatchCost = 0.6;   // an edge farther than this from its match is unclassified
constexpr double kMinMargin = 0.5;      // the best alternative must cost this much more
constexpr double kInf = std::numeric_limits<double>::infinity();
// Peaks (stripe_decode.hpp, step 5).
constexpr double kPeakWindow = 0.25;        // half-window, in stripe widths (the central half)
constexpr double kPeakMinHalfWindow = 2.5;  // camera pixels: at least 5 samples
constexpr double kPeakContrast = 0.5;       // of the designed modulation / mean
constexpr double kPeakMaxOffset = 0.125;    // stripe widths from the middle of the edges
constexpr double kPeakMaxPhaseSd = 2 * std::numbers::pi / 20;  // phase standard error: P / 20 px
constexpr double kPeakNoiseFloor = 0.5;  // grey levels (about the 8-bit quantisation)

struct Feature {
  double x = 0;  // camera column (sub-pixel, pixel-edge coordinates)
  double u = 0;  // projector column
  double confidence = 0;
};

double match_cost(const cv::Vec3d& a, const cv::Vec3d& b) {
  const cv::Vec3d d = a - b;
  return d.dot(d);
}

// Sub-pixel colour edges of one row: positions in camera columns.
std::vector<double> row_edges(const std::vector<cv::Vec3d>& q, double threshold) {
  const int w = static_cast<int>(q.size());
  std::vector<double> g(static_cast<std::size_t>(w), 0.0);  // g[x]: boundary between x-1 and x
  for (int x = 1; x < w; ++x) {
    const cv::Vec3d d = q[x] - q[x - 1];
    g[x] = std::abs(d[0]) + std::abs(d[1]) + std::abs(d[2]);
  }
  std::vector<double> edges;
  for (int x = 1; x < w; ++x) {
    const double left = g[x - 1];
    const double right = x + 1 < w ? g[x + 1] : 0.0;
    if (g[x] < threshold || g[x] < left || g[x] <= right) continue;
    const double curvature = left - 2 * g[x] + right;
    double offset = curvature < 0 ? 0.5 * (left - right) / curvature : 0.0;
    offset = std::clamp(offset, -0.5, 0.5);
    edges.push_back(x + offset);
  }
  return edges;
}

// The mean colour around camera column `at` (pixel-edge coordinates), clamped to the row.
cv::Vec3d sample(const std::vector<cv::Vec3d>& rgb, double at, double gap) {
  const int w = static_cast<int>(rgb.size());
  const int centre = std::clamp(static_cast<int>(std::floor(at)), 0, w - 1);
  const int half = gap >= 6 ? 1 : 0;
  cv::Vec3d sum(0, 0, 0);
  int count = 0;
  for (int x = std::max(0, centre - half); x <= std::min(w - 1, centre + half); ++x, ++count)
    sum += rgb[x];
  return sum / count;
}

// The colours of the stripes around `edges` (edges.size() + 1 of them), each sampled at the middle
// of its stripe (the outer two as far out as the neighbouring stripe is wide).
std::vector<cv::Vec3d> stripe_colours(const std::vector<cv::Vec3d>& rgb,
                                      const std::vector<double>& edges, double default_gap) {
  const int m = static_cast<int>(edges.size());
  std::vector<cv::Vec3d> between(static_cast<std::size_t>(m + 1));
  if (m == 0) return between;
  for (int i = 0; i <= m; ++i) {
    double a, b;
    if (i == 0) {
      const double gap = m > 1 ? edges[1] - edges[0] : default_gap;
      a = edges[0] - gap, b = edges[0];
    } else if (i == m) {
      const double gap = m > 1 ? edges[m - 1] - edges[m - 2] : default_gap;
      a = edges[m - 1], b = edges[m - 1] + gap;
    } else {
      a = edges[i - 1], b = edges[i];
    }
    between[i] = sample(rgb, 0.5 * (a + b), b - a);
  }
  return between;
}

// One matched observed edge: its projected edge (or -1: refused) and confidence.
struct EdgeMatch {
  int projected = -1;
  double confidence = 0;
};

// Forward-backward DP (stripe_decode.hpp, steps 3 and 4).
std::vector<EdgeMatch> match_edges(const std::vector<cv::Vec3d>& observed,
                                   const std::vector<cv::Vec3d>& projected) {
  const int m = static_cast<int>(observed.size());
  const int n = static_cast<int>(projected.size());
  std::vector<EdgeMatch> result(static_cast<std::size_t>(m));
  if (m == 0 || n == 0) return result;
  const auto at = [n](int i, int j) { return static_cast<std::size_t>(i) * (n + 1) + j; };
  std::vector<double> cost(static_cast<std::size_t>(m) * n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j)
      cost[static_cast<std::size_t>(i) * n + j] = match_cost(observed[i], projected[j]);
  const auto c = [&](int i, int j) { return cost[static_cast<std::size_t>(i) * n + j]; };
  // forward[i][j]: best cost of observed 0..i-1 and projected 0..j-1 consumed.
  std::vector<double> forward(static_cast<std::size_t>(m + 1) * (n + 1));
  for (int j = 0; j <= n; ++j) forward[at(0, j)] = 0.0;
  for (int i = 1; i <= m; ++i) {
    forward[at(i, 0)] = i * kSkipObserved;
    for (int j = 1; j <= n; ++j)
      forward[at(i, j)] =
          std::min({forward[at(i - 1, j - 1)] + c(i - 1, j - 1),
                    forward[at(i - 1, j)] + kSkipObserved, forward[at(i, j - 1)] + kSkipProjected});
  }
  // backward[i][j]: best cost of finishing from there (trailing projected edges free).
  std::vector<double> backward(static_cast<std::size_t>(m + 1) * (n + 1));
  for (int j = 0; j <= n; ++j) backward[at(m, j)] = 0.0;
  for (int i = m - 1; i >= 0; --i) {
    backward[at(i, n)] = (m - i) * kSkipObserved;
    for (int j = n - 1; j >= 0; --j)
      backward[at(i, j)] =
          std::min({c(i, j) + backward[at(i + 1, j + 1)], kSkipObserved + backward[at(i + 1, j)],
                    kSkipProjected + backward[at(i, j + 1)]});
  }
  for (int i = 0; i < m; ++i) {
    double best = kInf, second = kInf;
    int best_j = -1;
    for (int j = 0; j < n; ++j) {
      const double total = forward[at(i, j)] + c(i, j) + backward[at(i + 1, j + 1)];
      if (total < best) {
        second = best;
        best = total;
        best_j = j;
      } else if (total < second) {
        second = total;
      }
    }
    double skipped = kInf;
    for (int j = 0; j <= n; ++j)
      skipped = std::min(skipped, forward[at(i, j)] + kSkipObserved + backward[at(i + 1, j)]);
    if (skipped <= best) continue;  // spurious
    second = std::min(second, skipped);
    const double own = c(i, best_j);
    const double margin = second - best;
    if (own > kMaxMatchCost || margin < kMinMargin) continue;
    result[static_cast<std::size_t>(i)].projected = best_j;
    result[static_cast<std::size_t>(i)].confidence =
        std::min(1.0, margin / 2.0) * (1.0 - own / kMaxMatchCost);
  }
  return result;
}

// The luminance peak of the stripe between camera columns a < b (stripe_decode.hpp, step 5),
// or NaN when refused. The luminance is summed over the channels the stripe's colour lights.
double stripe_peak(const std::vector<cv::Vec3d>& rgb, const cv::Vec3d& colour, double a, double b,
                   double border_level, double min_signal) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const int columns = static_cast<int>(rgb.size());
  const cv::Vec3d mask(colour[0] > 0.5, colour[1] > 0.5, colour[2] > 0.5);
  const auto y = [&](int x) { return rgb[x].dot(mask); };
  const double period = b - a, middle = 0.5 * (a + b);
  const double half = std::max(kPeakWindow * period, kPeakMinHalfWindow);
  const double omega = 2.0 * std::numbers::pi / period;
  // Least squares of y = c0 + c1 cos(omega t) + c2 sin(omega t), t = x + 0.5 - middle.
  cv::Matx33d normal = cv::Matx33d::zeros();
  cv::Vec3d rhs(0, 0, 0);
  int n = 0;
  const int first = std::max(0, static_cast<int>(std::ceil(middle - half - 0.5)));
  const int last = std::min(columns - 1, static_cast<int>(std::floor(middle + half - 0.5)));
  for (int x = first; x <= last; ++x, ++n) {
    const double t = x + 0.5 - middle;
    const cv::Vec3d basis(1.0, std::cos(omega * t), std::sin(omega * t));
    normal += basis * basis.t();
    rhs += basis * y(x);
  }
  if (n < 5) return nan;
  bool invertible = false;
  const cv::Matx33d inverse = normal.inv(cv::DECOMP_CHOLESKY, &invertible);
  if (!invertible) return nan;
  const cv::Vec3d c = inverse * rhs;
  double residual = 0;
  for (int x = first; x <= last; ++x) {
    const double t = x + 0.5 - middle;
    const double r = y(x) - (c[0] + c[1] * std::cos(omega * t) + c[2] * std::sin(omega * t));
    residual += r * r;
  }
  const double sigma = std::max(kPeakNoiseFloor, std::sqrt(residual / (n - 3)));
  const double amplitude = std::hypot(c[1], c[2]);
  if (!(c[1] > 0) || !(c[0] > 0)) return nan;  // (a) a trough, or no light
  // (b) contrast: the peak rises min_signal above the borders, and at least kPeakContrast of the
  // pattern's own modulation relative to the stripe's mean level.
  const double designed = (1.0 - border_level) / (1.0 + border_level);
  if (2.0 * amplitude < min_signal || amplitude < kPeakContrast * designed * c[0]) return nan;
  // (c) place: near the middle of the stripe.
  const double phase = std::atan2(c[2], c[1]);
  const double offset = phase / omega;
  if (std::abs(offset) > kPeakMaxOffset * period) return nan;
  // (d) precision: the standard error of the phase, from the fit's covariance and the residuals.
  const cv::Vec3d gradient(0.0, -c[2] / (amplitude * amplitude), c[1] / (amplitude * amplitude));
  const double phase_sd = sigma * std::sqrt(gradient.dot(inverse * gradient));
  if (!(phase_sd <= kPeakMaxPhaseSd)) return nan;
  return middle + offset;
}

}  // namespace

cv::Vec3d normalised_colour_change(const cv::Vec3d& left, const cv::Vec3d& right,
                                   double floor_level) {
  double brightest = floor_level;
  for (int ch = 0; ch < 3; ++ch) brightest = std::max({brightest, left[ch], right[ch]});
  cv::Vec3d change;
  for (int ch = 0; ch < 3; ++ch)
    change[ch] = (right[ch] - left[ch]) / std::max({left[ch], right[ch], 0.3 * brightest});
  return change;
}

DecodedMap decode_stripes(const cv::Mat& frame, const StripeCode& code, double min_signal) {
  DecodedMap map = empty_decoded_map(frame.size());
  const int stripes = static_cast<int>(code.colours.size());
  const double w = code.stripe_width;
  std::vector<cv::Vec3d> projected;  // expected change at each projected edge
  for (int e = 0; e + 1 < stripes; ++e)
    projected.push_back(
        normalised_colour_change(code.colours[e] * 255.0, code.colours[e + 1] * 255.0, 0.0));

  const int width = frame.cols;
  std::vector<cv::Vec3d> rgb(static_cast<std::size_t>(width)), q(static_cast<std::size_t>(width));
  for (int r = 0; r < frame.rows; ++r) {
    const cv::Vec3b* row = frame.ptr<cv::Vec3b>(r);
    for (int x = 0; x < width; ++x) {
      rgb[x] = cv::Vec3d(row[x][2], row[x][1], row[x][0]);
      const double top = std::max({rgb[x][0], rgb[x][1], rgb[x][2]});
      if (code.luminance_peaks)
        q[x] = top >= min_signal ? rgb[x] / top : cv::Vec3d(0, 0, 0);
      else
        q[x] = rgb[x] / 255.0;
    }
    std::vector<double> edges = row_edges(q, code.luminance_peaks ? 0.25 : min_signal / 255.0);
    // Edges whose colour changes by less than min_signal in every channel are noise: dropped,
    // and the stripe colours sampled again between the remaining edges.
    std::vector<cv::Vec3d> between = stripe_colours(rgb, edges, w);
    std::vector<double> strong;
    for (std::size_t i = 0; i < edges.size(); ++i) {
      const cv::Vec3d step = between[i + 1] - between[i];
      if (std::max({std::abs(step[0]), std::abs(step[1]), std::abs(step[2])}) >= min_signal)
        strong.push_back(edges[i]);
    }
    if (strong.size() != edges.size()) {
      edges = strong;
      between = stripe_colours(rgb, edges, w);
    }
    const int m = static_cast<int>(edges.size());
    if (m == 0) continue;
    std::vector<cv::Vec3d> observed(static_cast<std::size_t>(m));
    for (int i = 0; i < m; ++i)
      observed[i] = normalised_colour_change(between[i], between[i + 1], min_signal);
    std::vector<EdgeMatch> matches = match_edges(observed, projected);
    // Keep only runs of at least `window` accepted edges matched to consecutive projected edges:
    // a run that long is a window of the De Bruijn sequence, unique by construction.
    for (int start = 0; start < m;) {
      int end = start + 1;
      if (matches[start].projected >= 0)
        while (end < m && matches[end].projected >= 0 &&
               matches[end].projected == matches[end - 1].projected + 1)
          ++end;
      if (end - start < code.window)
        for (int i = start; i < end; ++i) matches[i].projected = -1;
      start = end;
    }

    std::vector<Feature> features;
    for (int i = 0; i < m; ++i) {
      if (matches[i].projected < 0) continue;
      features.push_back({edges[i], (matches[i].projected + 1) * w, matches[i].confidence});
      if (!code.luminance_peaks || i + 1 >= m) continue;
      if (matches[i + 1].projected != matches[i].projected + 1) continue;
      const cv::Vec3d& hue = code.colours[static_cast<std::size_t>(matches[i].projected + 1)];
      const double peak =
          stripe_peak(rgb, hue, edges[i], edges[i + 1], code.border_level, min_signal);
      if (std::isnan(peak)) continue;
      features.push_back({peak, (matches[i].projected + 1.5) * w,
                          std::min(matches[i].confidence, matches[i + 1].confidence)});
    }
    double* u_row = map.u.ptr<double>(r);
    double* conf_row = map.confidence.ptr<double>(r);
    const int count = static_cast<int>(features.size());
    for (int k = 0; k < count; ++k) {
      const Feature& f = features[k];
      const Feature& before = features[std::max(0, k - 1)];
      const Feature& after = features[std::min(count - 1, k + 1)];
      if (count < 2 || after.x <= before.x) continue;
      const double slope = (after.u - before.u) / (after.x - before.x);
      if (!(slope > 0)) continue;
      const int c = static_cast<int>(std::floor(f.x));
      if (c < 0 || c >= width || f.confidence <= conf_row[c]) continue;
      u_row[c] = f.u + slope * (c + 0.5 - f.x);
      conf_row[c] = f.confidence;
    }
  }
  return map;
}

}  // namespace slvs::inline coded
