// grey_ramp and rainbow (direct_code.hpp).
#include <slvs/coded/direct_code.hpp>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace slvs::inline coded {
namespace {

// (R, G, B) in [0, 1] of the fully saturated hue `degrees` in [0, 360).
cv::Vec3d hue_colour(double degrees) {
  const double h = degrees / 60.0;
  const int sector = std::clamp(static_cast<int>(std::floor(h)), 0, 5);
  const double f = h - sector;
  switch (sector) {
    case 0:
      return {1, f, 0};
    case 1:
      return {1 - f, 1, 0};
    case 2:
      return {0, 1, f};
    case 3:
      return {0, 1 - f, 1};
    case 4:
      return {f, 0, 1};
    default:
      return {1, 0, 1 - f};
  }
}

// Hue in degrees, (-60, 300], of a colour with max > min.
double hue_of(const cv::Vec3d& rgb) {
  const double top = std::max({rgb[0], rgb[1], rgb[2]});
  const double bottom = std::min({rgb[0], rgb[1], rgb[2]});
  const double range = top - bottom;
  double h;
  if (top == rgb[0])
    h = 60.0 * (rgb[1] - rgb[2]) / range;
  else if (top == rgb[1])
    h = 60.0 * ((rgb[2] - rgb[0]) / range + 2.0);
  else
    h = 60.0 * ((rgb[0] - rgb[1]) / range + 4.0);
  return h > 300.0 ? h - 360.0 : h;
}

cv::Mat to_grey_double(const cv::Mat& frame) {
  cv::Mat grey = frame;
  if (frame.channels() == 3) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  cv::Mat out;
  grey.convertTo(out, CV_64F);
  return out;
}

class DirectCodePattern final : public Pattern {
 public:
  DirectCodePattern(PatternKind kind, const PatternOptions& options)
      : kind_(kind), options_(options) {}

  PatternKind kind() const override { return kind_; }

  PatternTraits traits() const override {
    PatternTraits t;
    t.axes = CodedAxes::kColumns;
    t.dense = true;
    t.frames = frame_count();
    if (kind_ == PatternKind::kGreyRamp) {
      t.colour = false;
      t.one_shot = false;
      t.code_width_u = std::max(1.0, options_.width / 255.0);
    } else {
      t.colour = true;
      t.one_shot = !options_.one_shot.rainbow_white_reference;
      t.code_width_u = std::max(1.0, options_.width / 1020.0);  // 4 sectors of 255 levels
    }
    return t;
  }

  std::vector<cv::Mat> generate() const override {
    const int width = options_.width, height = options_.height;
    std::vector<cv::Mat> images;
    if (kind_ == PatternKind::kGreyRamp) {
      cv::Mat wedge(height, width, CV_8UC1);
      for (int x = 0; x < width; ++x)
        wedge.col(x).setTo(cv::Scalar(std::round(255.0 * (x + 0.5) / width)));
      images.push_back(wedge);
      images.push_back(cv::Mat(height, width, CV_8UC1, cv::Scalar(255)));
      if (options_.one_shot.grey_ramp_black_frame)
        images.push_back(cv::Mat(height, width, CV_8UC1, cv::Scalar(0)));
      return images;
    }
    cv::Mat rainbow(height, width, CV_8UC3);
    for (int x = 0; x < width; ++x) {
      const cv::Vec3d rgb = hue_colour(240.0 * (x + 0.5) / width);
      rainbow.col(x).setTo(
          cv::Scalar(std::round(255 * rgb[2]), std::round(255 * rgb[1]), std::round(255 * rgb[0])));
    }
    images.push_back(rainbow);
    if (options_.one_shot.rainbow_white_reference)
      images.push_back(cv::Mat(height, width, CV_8UC3, cv::Scalar(255, 255, 255)));
    return images;
  }

  DecodedMap decode(const std::vector<cv::Mat>& frames) const override {
    const bool grey = kind_ == PatternKind::kGreyRamp;
    check_frames(frames, frame_count(), !grey, to_string(kind_));
    return grey ? decode_grey_ramp(frames) : decode_rainbow(frames);
  }

 private:
  int frame_count() const {
    if (kind_ == PatternKind::kGreyRamp) return options_.one_shot.grey_ramp_black_frame ? 3 : 2;
    return options_.one_shot.rainbow_white_reference ? 2 : 1;
  }

  DecodedMap decode_grey_ramp(const std::vector<cv::Mat>& frames) const {
    DecodedMap map = empty_decoded_map(frames[0].size());
    const cv::Mat wedge = to_grey_double(frames[0]);
    const cv::Mat flat = to_grey_double(frames[1]);
    const cv::Mat black =
        frames.size() > 2 ? to_grey_double(frames[2]) : cv::Mat::zeros(wedge.size(), CV_64F);
    const double inverse_gamma = 1.0 / options_.one_shot.gamma;
    for (int y = 0; y < wedge.rows; ++y)
      for (int x = 0; x < wedge.cols; ++x) {
        const double ambient = black.at<double>(y, x);
        const double signal = flat.at<double>(y, x) - ambient;
        if (signal < options_.one_shot.min_signal) continue;
        const double ratio = (wedge.at<double>(y, x) - ambient) / signal;
        if (ratio < -0.05 || ratio > 1.05) continue;
        map.u.at<double>(y, x) =
            options_.width * std::pow(std::clamp(ratio, 0.0, 1.0), inverse_gamma);
        map.confidence.at<double>(y, x) = std::min(1.0, signal / 255.0);
      }
    return map;
  }

  DecodedMap decode_rainbow(const std::vector<cv::Mat>& frames) const {
    DecodedMap map = empty_decoded_map(frames[0].size());
    const bool reference = frames.size() > 1;
    const double inverse_gamma = 1.0 / options_.one_shot.gamma;
    const double min_signal = options_.one_shot.min_signal;
    for (int y = 0; y < frames[0].rows; ++y)
      for (int x = 0; x < frames[0].cols; ++x) {
        const cv::Vec3b pixel = frames[0].at<cv::Vec3b>(y, x);
        const cv::Vec3d raw(pixel[2], pixel[1], pixel[0]);
        const double largest = std::max({raw[0], raw[1], raw[2]});
        if (largest < min_signal) continue;
        cv::Vec3d linear;
        bool usable = true;
        for (int ch = 0; ch < 3; ++ch) {
          double scale = 255.0;
          if (reference) {
            scale = frames[1].at<cv::Vec3b>(y, x)[2 - ch];
            if (scale < min_signal) usable = false;
          }
          linear[ch] =
              std::pow(std::clamp(raw[ch] / std::max(scale, 1.0), 0.0, 1.0), inverse_gamma);
        }
        if (!usable) continue;
        const double top = std::max({linear[0], linear[1], linear[2]});
        const double bottom = std::min({linear[0], linear[1], linear[2]});
        if (top <= 0) continue;
        const double saturation = (top - bottom) / top;
        if (saturation < 0.5) continue;
        const double hue = hue_of(linear);
        if (hue < -6.0 || hue > 246.0) continue;
        map.u.at<double>(y, x) = options_.width * std::clamp(hue, 0.0, 240.0) / 240.0;
        map.confidence.at<double>(y, x) = saturation * std::min(1.0, largest / 128.0);
      }
    return map;
  }

  PatternKind kind_;
  PatternOptions options_;
};

}  // namespace

std::unique_ptr<Pattern> make_direct_code_pattern(PatternKind kind, const PatternOptions& options) {
  return std::make_unique<DirectCodePattern>(kind, options);
}

}  // namespace slvs::inline coded
