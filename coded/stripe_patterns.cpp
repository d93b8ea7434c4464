// debruijn_stripes and pages_debruijn: generation, traits, decoding (stripe_patterns.hpp).
#include <slvs/coded/stripe_patterns.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <slvs/coded/debruijn.hpp>

namespace slvs::inline coded {
namespace {

// The widest stripes fitting `stripes` of them in `width` columns (at least 2), or the option.
int stripe_width_for(const PatternOptions& options, int stripes) {
  if (options.one_shot.stripe_width > 0) return options.one_shot.stripe_width;
  return std::max(2, options.width / stripes);
}

class StripePattern final : public Pattern {
 public:
  StripePattern(PatternKind kind, const PatternOptions& options)
      : kind_(kind),
        options_(options),
        code_(kind == PatternKind::kPagesDebruijn ? pages_stripe_code(options)
                                                  : debruijn_stripe_code(options)) {}

  PatternKind kind() const override { return kind_; }

  PatternTraits traits() const override {
    PatternTraits t;
    t.axes = CodedAxes::kColumns;
    t.colour = true;
    t.one_shot = true;
    t.frames = 1;
    t.code_width_u = code_.stripe_width;
    t.dense = false;
    return t;
  }

  std::vector<cv::Mat> generate() const override {
    cv::Mat image(options_.height, options_.width, CV_8UC3);
    const int w = code_.stripe_width;
    const int stripes = static_cast<int>(code_.colours.size());
    const double border = options_.one_shot.pages_border_level;
    for (int x = 0; x < options_.width; ++x) {
      const int s = std::min(x / w, stripes - 1);
      double level = 1.0;
      if (code_.luminance_peaks) {
        if (x >= stripes * w) {
          level = border;
        } else {
          const double t = (x + 0.5 - (s + 0.5) * w) / w;
          level = border + (1.0 - border) * 0.5 * (1.0 + std::cos(2.0 * std::numbers::pi * t));
        }
      }
      const cv::Vec3d& rgb = code_.colours[s];
      const cv::Vec3b bgr(cv::saturate_cast<uchar>(255.0 * level * rgb[2]),
                          cv::saturate_cast<uchar>(255.0 * level * rgb[1]),
                          cv::saturate_cast<uchar>(255.0 * level * rgb[0]));
      for (int y = 0; y < options_.height; ++y) image.at<cv::Vec3b>(y, x) = bgr;
    }
    return {image};
  }

  DecodedMap decode(const std::vector<cv::Mat>& frames) const override {
    check_frames(frames, 1, true, to_string(kind_));
    return decode_stripes(frames[0], code_, options_.one_shot.min_signal);
  }

 private:
  PatternKind kind_;
  PatternOptions options_;
  StripeCode code_;
};

}  // namespace

StripeCode debruijn_stripe_code(const PatternOptions& options) {
  const OneShotOptions& o = options.one_shot;
  const std::vector<int> transitions = de_bruijn_sequence(o.debruijn_symbols, o.debruijn_order);
  const int all = static_cast<int>(transitions.size()) + 1;
  StripeCode code;
  code.stripe_width = stripe_width_for(options, all);
  code.window = o.debruijn_order;
  const int stripes = std::max(2, std::min(all, options.width / code.stripe_width));
  // XOR masks as (R, G, B) bits: red, green, blue, red+blue, green+blue.
  static constexpr int kMasks[5][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
  int colour[3] = {0, 0, 0};
  code.colours.push_back(cv::Vec3d(0, 0, 0));
  for (int s = 1; s < stripes; ++s) {
    const int* mask = kMasks[transitions[static_cast<std::size_t>(s - 1)]];
    for (int ch = 0; ch < 3; ++ch) colour[ch] ^= mask[ch];
    code.colours.push_back(cv::Vec3d(colour[0], colour[1], colour[2]));
  }
  return code;
}

StripeCode pages_stripe_code(const PatternOptions& options) {
  const OneShotOptions& o = options.one_shot;
  const int hues = o.pages_hues;
  const std::vector<int> steps = de_bruijn_sequence(hues - 1, o.pages_order);
  const int all = static_cast<int>(steps.size()) + 1;
  StripeCode code;
  code.luminance_peaks = true;
  code.border_level = o.pages_border_level;
  code.window = o.pages_order;
  code.stripe_width = stripe_width_for(options, all);
  const int stripes = std::max(2, std::min(all, options.width / code.stripe_width));
  static const cv::Vec3d kHues[6] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1},
                                     {1, 1, 0}, {0, 1, 1}, {1, 0, 1}};
  int hue = 0;
  code.colours.push_back(kHues[0]);
  for (int s = 1; s < stripes; ++s) {
    hue = (hue + 1 + steps[static_cast<std::size_t>(s - 1)]) % hues;
    code.colours.push_back(kHues[hue]);
  }
  return code;
}

std::unique_ptr<Pattern> make_stripe_pattern(PatternKind kind, const PatternOptions& options) {
  return std::make_unique<StripePattern>(kind, options);
}

}  // namespace slvs::inline coded
