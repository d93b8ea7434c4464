// nary_gray (Caspi, Kiryati and Shamir 1998): an n-ary Gray code whose symbols are colours.
#include <algorithm>
#include <cmath>

#include <slvs/coded/gray_code.hpp>
#include <slvs/coded/time_code_internal.hpp>

namespace slvs::inline coded::time_code_detail {
namespace {

class NaryGrayPattern final : public Pattern {
 public:
  explicit NaryGrayPattern(const PatternOptions& o) : o_(o) {
    levels_ = o.time.levels;
    symbols_ = levels_ * levels_ * levels_;
    int frame = 2;
    for (CodedAxes axis : axis_list(o.axes)) {
      Axis a{axis, extent_of(axis, o), 1, frame};
      long long words = symbols_;
      while (words < a.extent) {
        words *= symbols_;
        ++a.digits;
      }
      frame += a.digits;
      axes_.push_back(a);
    }
    frames_ = frame;
    const cv::Matx33d crosstalk(o.time.crosstalk.data());
    inverse_ = crosstalk.inv();
    for (int c = 0; c < 3; ++c)
      for (int l = 0; l < levels_; ++l)
        expected_[c][l] = std::pow(double(l) / (levels_ - 1), o.time.projector_gamma[c]);
  }

  PatternKind kind() const override { return PatternKind::kNaryGray; }
  PatternTraits traits() const override {
    PatternTraits t;
    t.axes = o_.axes;
    t.colour = true;
    t.frames = frames_;
    return t;
  }

  // White, black, then per axis (columns first) one colour frame per digit of the n-ary Gray
  // word of the pixel index, most significant first. Symbol s (0..levels^3 - 1) is the colour
  // whose (R, G, B) levels are the 3-digit levels-ary Gray word of s, so consecutive symbols
  // also differ in one channel by one level; level l is the value round(255 l / (levels - 1)).
  std::vector<cv::Mat> generate() const override {
    std::vector<cv::Mat> out;
    out.push_back(cv::Mat(o_.height, o_.width, CV_8UC3, cv::Scalar(255, 255, 255)));
    out.push_back(cv::Mat(o_.height, o_.width, CV_8UC3, cv::Scalar(0, 0, 0)));
    for (const Axis& a : axes_) {
      std::vector<std::vector<int>> words(a.extent);
      for (int i = 0; i < a.extent; ++i) words[i] = nary_gray_digits(i, symbols_, a.digits);
      for (int d = 0; d < a.digits; ++d) {
        cv::Mat image(o_.height, o_.width, CV_8UC3);
        for (int y = 0; y < o_.height; ++y)
          for (int x = 0; x < o_.width; ++x)
            image.at<cv::Vec3b>(y, x) = colour_of(words[a.axis == CodedAxes::kRows ? y : x][d]);
        out.push_back(image);
      }
    }
    return out;
  }

  // Per pixel, with the white (W) and black (Bk) frames: K = A^-1 (W - Bk) is the reflectance
  // per projector channel (refused when any is below min_contrast); each code frame C gives
  // P = A^-1 (C - Bk) / K per channel, classified to the nearest expected level
  // (l / (levels - 1))^gamma; refused when it lies within min_margin of half the gap between two
  // levels from their midpoint (ambiguous colour). Confidence: the smallest such margin.
  DecodedMap decode(const std::vector<cv::Mat>& frames) const override {
    check_frames(frames, frames_, true, "nary_gray");
    const cv::Size size = frames[0].size();
    AxisMap maps[2] = {empty_axis_map(size), empty_axis_map(size)};
    std::vector<int> levels(3), digits;
    for (const Axis& a : axes_) {
      AxisMap& m = maps[a.axis == CodedAxes::kRows ? 1 : 0];
      digits.assign(a.digits, 0);
      for (int y = 0; y < size.height; ++y) {
        for (int x = 0; x < size.width; ++x) {
          const cv::Vec3d black = rgb(frames[1].at<cv::Vec3b>(y, x));
          const cv::Vec3d k = inverse_ * (rgb(frames[0].at<cv::Vec3b>(y, x)) - black);
          if (std::min({k[0], k[1], k[2]}) < std::max(o_.time.min_contrast, 1e-9)) continue;
          double margin = 1.0;
          for (int d = 0; d < a.digits; ++d) {
            const cv::Vec3d p = inverse_ * (rgb(frames[a.first + d].at<cv::Vec3b>(y, x)) - black);
            for (int c = 0; c < 3; ++c) levels[c] = classify(c, p[c] / k[c], margin);
            digits[d] = nary_gray_value(levels, levels_);
          }
          if (margin < o_.time.min_margin) continue;
          const int value = nary_gray_value(digits, symbols_);
          if (value >= a.extent) continue;
          m.coord.at<double>(y, x) = value + 0.5;
          m.confidence.at<double>(y, x) = margin;
        }
      }
    }
    return combine_dense(o_.axes, maps[0], maps[1], size);
  }

 private:
  struct Axis {
    CodedAxes axis;
    int extent;
    int digits;
    int first;  // first code frame
  };

  cv::Vec3b colour_of(int symbol) const {
    const std::vector<int> rgb_levels = nary_gray_digits(symbol, levels_, 3);
    const auto value = [&](int l) {
      return static_cast<uchar>(std::lround(255.0 * l / (levels_ - 1)));
    };
    return cv::Vec3b(value(rgb_levels[2]), value(rgb_levels[1]), value(rgb_levels[0]));  // BGR
  }
  static cv::Vec3d rgb(const cv::Vec3b& bgr) { return cv::Vec3d(bgr[2], bgr[1], bgr[0]); }

  // The level nearest to `value` in channel c; lowers `margin` to this channel's margin
  // |d_next - d_nearest| / gap (1 at a level or beyond the extreme levels, 0 at a midpoint).
  int classify(int c, double value, double& margin) const {
    const double* e = expected_[c];
    int nearest = 0;
    for (int l = 1; l < levels_; ++l)
      if (std::abs(value - e[l]) < std::abs(value - e[nearest])) nearest = l;
    const int other = value >= e[nearest] ? nearest + 1 : nearest - 1;
    if (other >= 0 && other < levels_) {
      const double gap = std::abs(e[other] - e[nearest]);
      const double m = (std::abs(value - e[other]) - std::abs(value - e[nearest])) / gap;
      margin = std::min(margin, m);
    }
    return nearest;
  }

  PatternOptions o_;
  int levels_ = 2, symbols_ = 8;
  std::vector<Axis> axes_;
  int frames_ = 0;
  cv::Matx33d inverse_;
  double expected_[3][6] = {};
};

}  // namespace

std::unique_ptr<Pattern> make_nary_gray_pattern(const PatternOptions& o) {
  return std::make_unique<NaryGrayPattern>(o);
}

}  // namespace slvs::inline coded::time_code_detail
