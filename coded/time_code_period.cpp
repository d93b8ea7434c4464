// gray_phase_shift and line_shift: a Gray code of the period index (with one complementary bit)
// and a fine measurement inside the period (N-step phase, or the temporal peak of shifted lines).
#include <algorithm>
#include <cmath>
#include <numbers>

#include <slvs/coded/gray_code.hpp>
#include <slvs/coded/time_code_internal.hpp>

namespace slvs::inline coded::time_code_detail {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

class PeriodPattern final : public Pattern {
 public:
  PeriodPattern(PatternKind kind, const PatternOptions& o) : kind_(kind), o_(o) {
    const int p = o.time.period;
    fine_frames_ = kind == PatternKind::kGrayPhaseShift ? o.time.phase_steps : p / o.time.line_step;
    int frame = 2;
    for (CodedAxes axis : axis_list(o.axes)) {
      Axis a;
      a.axis = axis;
      a.extent = extent_of(axis, o);
      a.periods = (a.extent + p - 1) / p;
      a.block = BitBlock{frame, bits_for(2 * a.periods), o.time.inverse};
      frame += a.block.frames();
      a.fine = frame;
      frame += fine_frames_;
      axes_.push_back(a);
    }
    frames_ = frame;
  }

  PatternKind kind() const override { return kind_; }
  PatternTraits traits() const override {
    PatternTraits t;
    t.axes = o_.axes;
    t.frames = frames_;
    // Phase: the codeword is the period, but a wrong period index is the only gross error; the
    // sub-pixel value is good to a fraction of a pixel. Lines: the line width.
    const double width = kind_ == PatternKind::kGrayPhaseShift ? 1.0 : o_.time.line_step;
    t.code_width_u = t.code_width_v = width;
    return t;
  }

  std::vector<cv::Mat> generate() const override {
    std::vector<cv::Mat> out = {uniform_frame(o_, 255), uniform_frame(o_, 0)};
    const int p = o_.time.period;
    for (const Axis& a : axes_) {
      append_bit_frames(out, a.axis, o_, a.block.bits, a.block.inverse, [&](int i) {
        return binary_to_gray(static_cast<std::uint32_t>(i / (p / 2)));
      });
      for (int f = 0; f < fine_frames_; ++f) {
        if (kind_ == PatternKind::kGrayPhaseShift) {
          // I_f = A + B cos(phi + 2 pi f / N), A = B = 127.5, phi = 2 pi u / P at the pixel centre.
          const double delta = kTwoPi * f / fine_frames_;
          out.push_back(stripe_image(a.axis, o_, [&](int i) -> uchar {
            const double phi = kTwoPi * ((i % p) + 0.5) / p;
            return static_cast<uchar>(std::lround(127.5 + 127.5 * std::cos(phi + delta)));
          }));
        } else {
          // Lines line_step wide, lit where (i mod P) / line_step == f.
          const int step = o_.time.line_step;
          out.push_back(stripe_image(
              a.axis, o_, [&](int i) -> uchar { return (i % p) / step == f ? 255 : 0; }));
        }
      }
    }
    return out;
  }

  DecodedMap decode(const std::vector<cv::Mat>& frames) const override {
    check_frames(frames, frames_, false, to_string(kind_));
    const std::vector<cv::Mat> grey = grey_frames(frames);
    const cv::Size size = grey[0].size();
    const References refs = references(grey[0], grey[1]);
    AxisMap maps[2] = {empty_axis_map(size), empty_axis_map(size)};
    for (const Axis& a : axes_)
      maps[a.axis == CodedAxes::kRows ? 1 : 0] = decode_axis(a, grey, refs);
    return combine_dense(o_.axes, maps[0], maps[1], size);
  }

 private:
  struct Axis {
    CodedAxes axis = CodedAxes::kColumns;
    int extent = 0;
    int periods = 0;
    BitBlock block;  // Gray code of floor(2 u / P)
    int fine = 0;    // first phase or line frame
  };

  // Per pixel: the in-period fraction f in [0, 1) and a confidence, or false (refused).
  //   phase: S = sum I_i sin(d_i), C = sum I_i cos(d_i), d_i = 2 pi i / N; phi = atan2(-S, C)
  //          in [0, 2 pi), f = phi / 2 pi; A = mean I_i, B = 2 sqrt(S^2 + C^2) / N; refused when
  //          B / A < min_modulation; confidence min(1, B / A).
  //   lines: the frame of the brightest value (cyclic over the period), refined by the centroid
  //          of it and its two cyclic neighbours less black (offset in [-1/2, 1/2]); the line
  //          centre is (frame + 1/2 + offset) * line_step. Refused when the peak over black
  //          is below min_margin of the contrast, or when a frame not next to the peak is within
  //          min_margin of the contrast of it; confidence min(1, that gap / contrast).
  bool fine_fraction(const std::vector<const uchar*>& f, int p, float black, float contrast,
                     double& fraction, double& confidence) const {
    const int n = fine_frames_;
    if (kind_ == PatternKind::kGrayPhaseShift) {
      double s = 0.0, c = 0.0, sum = 0.0;
      for (int i = 0; i < n; ++i) {
        const double value = f[i][p];
        s += value * sin_[i];
        c += value * cos_[i];
        sum += value;
      }
      const double mean = sum / n;
      const double modulation = 2.0 * std::sqrt(s * s + c * c) / n;
      if (!(mean > 0.0) || modulation / mean < o_.time.min_modulation) return false;
      double phi = std::atan2(-s, c);
      if (phi < 0.0) phi += kTwoPi;
      fraction = phi / kTwoPi;
      if (fraction >= 1.0) fraction = 0.0;
      confidence = std::min(1.0, modulation / mean);
      return true;
    }
    int best = 0;
    for (int i = 1; i < n; ++i)
      if (f[i][p] > f[best][p]) best = i;
    const int before = (best + n - 1) % n, after = (best + 1) % n;
    const double peak = f[best][p], lo = f[before][p], hi = f[after][p];
    double other = black;
    for (int i = 0; i < n; ++i)
      if (i != best && i != before && i != after) other = std::max<double>(other, f[i][p]);
    const double gap = (peak - other) / contrast;
    if ((peak - black) / contrast < o_.time.min_margin || gap < o_.time.min_margin) return false;
    // Centroid of the three black-subtracted values about the peak.
    const double a = std::max(0.0, lo - black), b = peak - black, c = std::max(0.0, hi - black);
    const double offset = std::clamp((c - a) / (a + b + c), -0.5, 0.5);
    const int step = o_.time.line_step;
    double q = (best + 0.5 + offset) * step / o_.time.period;
    if (q < 0.0) q += 1.0;
    if (q >= 1.0) q -= 1.0;
    fraction = q;
    confidence = std::min(1.0, gap);
    return true;
  }

  AxisMap decode_axis(const Axis& a, const std::vector<cv::Mat>& grey,
                      const References& refs) const {
    const cv::Size size = grey[0].size();
    AxisMap out = empty_axis_map(size);
    // The Gray word is read without refusing weak bits: near a stripe boundary one bit is weak
    // by nature and period_index makes either reading give the same period.
    const Words w = read_words(grey, refs, a.block);
    std::vector<const uchar*> f(fine_frames_);
    for (int i = 0; i < fine_frames_; ++i) f[i] = grey[a.fine + i].ptr<uchar>();
    const uchar* black = grey[1].ptr<uchar>();
    const float* contrast = refs.contrast.ptr<float>();
    const int* word = w.word.ptr<int>();
    double* coord = out.coord.ptr<double>();
    double* conf = out.confidence.ptr<double>();
    const int n = size.area();
    const double period = o_.time.period;
    for (int p = 0; p < n; ++p) {
      if (!(contrast[p] >= o_.time.min_contrast) || contrast[p] <= 0.0f) continue;
      double fraction = 0.0, confidence = 0.0;
      if (!fine_fraction(f, p, black[p], contrast[p], fraction, confidence)) continue;
      const int k2 = static_cast<int>(gray_to_binary(static_cast<std::uint32_t>(word[p])));
      if (k2 >= 2 * a.periods) continue;
      const int k = period_index(k2, fraction);
      const double u = period * (k + fraction);
      if (k < 0 || k >= a.periods || !(u >= 0.0 && u < a.extent)) continue;
      coord[p] = u;
      conf[p] = confidence;
    }
    return out;
  }

  PatternKind kind_;
  PatternOptions o_;
  std::vector<Axis> axes_;
  int fine_frames_ = 0;
  int frames_ = 0;
  std::vector<double> sin_ = precomputed(true), cos_ = precomputed(false);

  std::vector<double> precomputed(bool sine) const {
    std::vector<double> out;
    if (kind_ != PatternKind::kGrayPhaseShift) return out;
    for (int i = 0; i < o_.time.phase_steps; ++i) {
      const double d = kTwoPi * i / o_.time.phase_steps;
      out.push_back(sine ? std::sin(d) : std::cos(d));
    }
    return out;
  }
};

}  // namespace

std::unique_ptr<Pattern> make_period_pattern(PatternKind kind, const PatternOptions& o) {
  return std::make_unique<PeriodPattern>(kind, o);
}

}  // namespace slvs::inline coded::time_code_detail
