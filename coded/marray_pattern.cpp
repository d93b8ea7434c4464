// The M-array spot pattern: generation and window decoding (marray_pattern.hpp).
#include <slvs/coded/marray_pattern.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <unordered_map>

namespace slvs::inline coded {
namespace {

// Red, green, blue, yellow, cyan, magenta: no white, whose chromaticity a coloured surface moves
// farthest.
const cv::Vec3d kPalette[6] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {0, 1, 1}, {1, 0, 1}};

struct Spot {
  cv::Point2d centre;
  int colour = -1;  // palette index, -1: unclassified
  double colour_confidence = 0;
};

class MArrayPattern final : public Pattern {
 public:
  explicit MArrayPattern(const PatternOptions& options)
      : options_(options), array_(marray_of(options)) {
    for (int r = 0; r + array_.window <= array_.rows; ++r)
      for (int c = 0; c + array_.window <= array_.cols; ++c)
        table_.emplace(marray_window_code(array_, r, c), r * array_.cols + c);
  }

  PatternKind kind() const override { return PatternKind::kMarray; }

  PatternTraits traits() const override {
    PatternTraits t;
    t.axes = CodedAxes::kBoth;
    t.colour = true;
    t.one_shot = true;
    t.frames = 1;
    t.code_width_u = t.code_width_v = spacing();
    t.dense = false;
    return t;
  }

  std::vector<cv::Mat> generate() const override {
    cv::Mat image(options_.height, options_.width, CV_8UC3, cv::Scalar(0, 0, 0));
    const double s = spacing();
    const double radius = spot_radius();
    for (int r = 0; r < array_.rows; ++r)
      for (int c = 0; c < array_.cols; ++c) {
        const cv::Vec3d& rgb = kPalette[array_.at(r, c)];
        const cv::Vec3b bgr(static_cast<uchar>(255 * rgb[2]), static_cast<uchar>(255 * rgb[1]),
                            static_cast<uchar>(255 * rgb[0]));
        const double cx = (c + 0.5) * s, cy = (r + 0.5) * s;
        for (int y = static_cast<int>(cy - radius) - 1; y <= cy + radius; ++y)
          for (int x = static_cast<int>(cx - radius) - 1; x <= cx + radius; ++x) {
            const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
            if (x >= 0 && y >= 0 && x < image.cols && y < image.rows &&
                dx * dx + dy * dy <= radius * radius)
              image.at<cv::Vec3b>(y, x) = bgr;
          }
      }
    return {image};
  }

  DecodedMap decode(const std::vector<cv::Mat>& frames) const override {
    check_frames(frames, 1, true, "marray");
    const cv::Mat& frame = frames[0];
    DecodedMap map = empty_decoded_map(frame.size());
    const std::vector<Spot> spots = find_spots(frame);
    const int n = static_cast<int>(spots.size());
    if (n == 0) return map;

    // Buckets of spots for neighbour queries.
    const double bucket = std::max(4.0, std::sqrt(frame.total() / static_cast<double>(n)));
    const int bx = static_cast<int>(frame.cols / bucket) + 1,
              by = static_cast<int>(frame.rows / bucket) + 1;
    std::vector<std::vector<int>> buckets(static_cast<std::size_t>(bx * by));
    const auto bucket_of = [&](const cv::Point2d& p) {
      return std::clamp(static_cast<int>(p.y / bucket), 0, by - 1) * bx +
             std::clamp(static_cast<int>(p.x / bucket), 0, bx - 1);
    };
    for (int i = 0; i < n; ++i)
      buckets[static_cast<std::size_t>(bucket_of(spots[i].centre))].push_back(i);
    // Spots within `reach` of p.
    const auto near = [&](const cv::Point2d& p, double reach) {
      std::vector<int> found;
      const int rings = static_cast<int>(std::ceil(reach / bucket));
      const int cx = static_cast<int>(p.x / bucket), cy = static_cast<int>(p.y / bucket);
      for (int y = std::max(0, cy - rings); y <= std::min(by - 1, cy + rings); ++y)
        for (int x = std::max(0, cx - rings); x <= std::min(bx - 1, cx + rings); ++x)
          for (int i : buckets[static_cast<std::size_t>(y * bx + x)])
            if (cv::norm(spots[i].centre - p) <= reach) found.push_back(i);
      return found;
    };
    // The nearest spot to p within `reach`, or -1.
    const auto nearest = [&](const cv::Point2d& p, double reach, int except) {
      int best = -1;
      double best_d = reach;
      for (int i : near(p, reach)) {
        const double d = cv::norm(spots[i].centre - p);
        if (i != except && d <= best_d) best_d = d, best = i;
      }
      return best;
    };

    const double s = spacing();
    const int w = array_.window;
    const int first = w == 3 ? -1 : 0;  // window offsets relative to the spot
    const double cos40 = std::cos(40.0 * CV_PI / 180.0);
    for (int i = 0; i < n; ++i) {
      const Spot& spot = spots[i];
      if (spot.colour < 0) continue;
      // Neighbour reach: twice the nearest neighbour's distance.
      const int closest = nearest(spot.centre, 4.0 * bucket, i);
      if (closest < 0) continue;
      const double reach = 2.0 * cv::norm(spots[closest].centre - spot.centre);
      // The nearest neighbour in each axis direction.
      cv::Point2d step[4];  // +x, -x, +y, -y
      bool has[4] = {false, false, false, false};
      const cv::Point2d dirs[4] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
      double best_d[4] = {reach, reach, reach, reach};
      for (int j : near(spot.centre, reach)) {
        if (j == i) continue;
        const cv::Point2d d = spots[j].centre - spot.centre;
        const double len = cv::norm(d);
        for (int k = 0; k < 4; ++k)
          if (d.dot(dirs[k]) >= cos40 * len && len < best_d[k])
            best_d[k] = len, step[k] = d, has[k] = true;
      }
      if (!(has[0] || has[1]) || !(has[2] || has[3])) continue;
      const cv::Point2d a = has[0] ? step[0] : -step[1];
      const cv::Point2d b = has[2] ? step[2] : -step[3];
      const double tolerance = 0.35 * std::min(cv::norm(a), cv::norm(b));
      std::vector<int> symbols, members;
      double confidence = 1.0;
      bool complete = true;
      for (int dy = first; dy < first + w && complete; ++dy)
        for (int dx = first; dx < first + w && complete; ++dx) {
          const int j =
              dx == 0 && dy == 0 ? i : nearest(spot.centre + dx * a + dy * b, tolerance, -1);
          if (j < 0 || spots[j].colour < 0) {
            complete = false;
            break;
          }
          if (std::find(members.begin(), members.end(), j) != members.end()) {
            complete = false;  // two cells on one spot: the grid is too distorted here
            break;
          }
          members.push_back(j);
          symbols.push_back(spots[j].colour);
          confidence = std::min(confidence, spots[j].colour_confidence);
        }
      if (!complete) continue;
      const auto found = table_.find(marray_code_of(symbols, array_.symbols));
      if (found == table_.end()) continue;
      const int row = found->second / array_.cols - first;
      const int col = found->second % array_.cols - first;
      // Projector offset of the pixel centre through the local affine map s [a b]^-1.
      const int px = static_cast<int>(std::floor(spot.centre.x));
      const int py = static_cast<int>(std::floor(spot.centre.y));
      const double det = a.x * b.y - a.y * b.x;
      if (std::abs(det) < 1e-9 || px < 0 || py < 0 || px >= frame.cols || py >= frame.rows)
        continue;
      const cv::Point2d d(px + 0.5 - spot.centre.x, py + 0.5 - spot.centre.y);
      const double du = s * (b.y * d.x - b.x * d.y) / det;
      const double dv = s * (-a.y * d.x + a.x * d.y) / det;
      double& conf = map.confidence.at<double>(py, px);
      if (confidence <= conf) continue;
      conf = confidence;
      map.u.at<double>(py, px) = (col + 0.5) * s + du;
      map.v.at<double>(py, px) = (row + 0.5) * s + dv;
    }
    return map;
  }

 private:
  double spacing() const { return options_.one_shot.marray_spacing; }
  double spot_radius() const {
    return options_.one_shot.marray_spot_radius > 0 ? options_.one_shot.marray_spot_radius
                                                    : 0.3 * spacing();
  }

  std::vector<Spot> find_spots(const cv::Mat& frame) const {
    std::vector<cv::Mat> channels;
    cv::split(frame, channels);
    cv::Mat top = cv::max(cv::max(channels[0], channels[1]), channels[2]);
    cv::Mat mask;
    double threshold = cv::threshold(top, mask, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    threshold = std::max(threshold, options_.one_shot.min_signal);
    mask = top > threshold;
    cv::Mat labels, stats, centroids;
    const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    struct Sums {
      double weight = 0, x = 0, y = 0;
      cv::Vec3d rgb{0, 0, 0};
    };
    std::vector<Sums> sums(static_cast<std::size_t>(count));
    for (int y = 0; y < frame.rows; ++y) {
      const int* label = labels.ptr<int>(y);
      const cv::Vec3b* pixel = frame.ptr<cv::Vec3b>(y);
      const uchar* lum = top.ptr<uchar>(y);
      for (int x = 0; x < frame.cols; ++x) {
        if (label[x] == 0) continue;
        Sums& s = sums[static_cast<std::size_t>(label[x])];
        s.weight += lum[x];
        s.x += lum[x] * (x + 0.5);
        s.y += lum[x] * (y + 0.5);
        s.rgb += cv::Vec3d(pixel[x][2], pixel[x][1], pixel[x][0]);
      }
    }
    std::vector<Spot> spots;
    for (int l = 1; l < count; ++l) {
      const int left = stats.at<int>(l, cv::CC_STAT_LEFT),
                top_y = stats.at<int>(l, cv::CC_STAT_TOP);
      const int width = stats.at<int>(l, cv::CC_STAT_WIDTH),
                height = stats.at<int>(l, cv::CC_STAT_HEIGHT);
      const int area = stats.at<int>(l, cv::CC_STAT_AREA);
      if (area < 3 || left == 0 || top_y == 0 || left + width >= frame.cols ||
          top_y + height >= frame.rows)
        continue;
      const Sums& s = sums[static_cast<std::size_t>(l)];
      Spot spot;
      spot.centre = cv::Point2d(s.x / s.weight, s.y / s.weight);
      const cv::Vec3d mean = s.rgb / area;
      const double largest = std::max({mean[0], mean[1], mean[2]});
      const cv::Vec3d chroma = mean / largest;
      double best = std::numeric_limits<double>::infinity(), second = best;
      int best_k = -1;
      for (int k = 0; k < array_.symbols; ++k) {
        const double d = cv::norm(chroma - kPalette[k]);
        if (d < best)
          second = best, best = d, best_k = k;
        else if (d < second)
          second = d;
      }
      if (best < 0.45 && second >= best + 0.3) {
        spot.colour = best_k;
        spot.colour_confidence = 1.0 - best / 0.45;
      }
      spots.push_back(spot);
    }
    return spots;
  }

  PatternOptions options_;
  MArray array_;
  std::unordered_map<std::int64_t, int> table_;  // window code -> top-left cell (r * cols + c)
};

}  // namespace

MArray marray_of(const PatternOptions& options) {
  const OneShotOptions& o = options.one_shot;
  return make_marray(options.height / o.marray_spacing, options.width / o.marray_spacing,
                     o.marray_colours, o.marray_window, o.marray_min_distance, o.marray_seed);
}

std::unique_ptr<Pattern> make_marray_pattern(const PatternOptions& options) {
  return std::make_unique<MArrayPattern>(options);
}

}  // namespace slvs::inline coded
