// make_time_code_pattern: the family's option checks and dispatch; the stripe codes (binary,
// gray, with Trobina's sub-pixel edges) and opencv_gray.
#include <slvs/coded/time_code.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>

#include <slvs/coded/gray_code.hpp>
#include <slvs/coded/time_code_internal.hpp>

namespace slvs::inline coded {

using namespace time_code_detail;

namespace {

[[noreturn]] void bad(const std::string& field, const std::string& rule, const std::string& got) {
  throw std::invalid_argument("time." + field + ": " + rule + ", got " + got);
}
std::string str(double x) {
  std::string s = std::to_string(x);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

void check_options(PatternKind kind, const PatternOptions& po) {
  const TimeCodeOptions& o = po.time;
  const bool stripes = kind == PatternKind::kBinary || kind == PatternKind::kGray;
  const bool period = kind == PatternKind::kGrayPhaseShift || kind == PatternKind::kLineShift;
  if (kind == PatternKind::kOpencvGray) {
    if (o.opencv_black_threshold < 0 || o.opencv_black_threshold > 255)
      bad("opencv_black_threshold", "must be in 0..255", std::to_string(o.opencv_black_threshold));
    if (o.opencv_white_threshold < 0 || o.opencv_white_threshold > 255)
      bad("opencv_white_threshold", "must be in 0..255", std::to_string(o.opencv_white_threshold));
    return;
  }
  if (!(o.min_contrast >= 0.0 && o.min_contrast <= 255.0))
    bad("min_contrast", "must be in [0, 255]", str(o.min_contrast));
  if (!(o.min_margin >= 0.0 && o.min_margin < 1.0))
    bad("min_margin", "must be in [0, 1)", str(o.min_margin));
  if (stripes) {
    if (o.bits < 0 || o.bits > 30) bad("bits", "must be in 0..30", std::to_string(o.bits));
  } else if (o.edges != EdgeMethod::kNone) {
    bad("edges", "only binary and gray locate edges (none here)", to_string(o.edges));
  }
  if (o.edges == EdgeMethod::kPositiveNegative && !o.inverse)
    bad("edges", "positive_negative needs time.inverse = true", to_string(o.edges));
  if (kind == PatternKind::kNaryGray) {
    if (o.levels < 2 || o.levels > 6) bad("levels", "must be in 2..6", std::to_string(o.levels));
    for (double a : o.crosstalk)
      if (!std::isfinite(a)) bad("crosstalk", "entries must be finite", str(a));
    const cv::Matx33d a(o.crosstalk.data());
    if (!(std::abs(cv::determinant(a)) > 1e-9))
      bad("crosstalk", "must be invertible", "determinant " + str(cv::determinant(a)));
    for (double g : o.projector_gamma)
      if (!(g > 0.0 && g <= 10.0)) bad("projector_gamma", "each must be in (0, 10]", str(g));
  }
  if (period) {
    if (o.period < 4 || o.period % 2 != 0 || o.period > 16384)
      bad("period", "must be even and in 4..16384", std::to_string(o.period));
  }
  if (kind == PatternKind::kGrayPhaseShift) {
    if (o.phase_steps < 3 || o.phase_steps > 64)
      bad("phase_steps", "must be in 3..64", std::to_string(o.phase_steps));
    if (!(o.min_modulation > 0.0 && o.min_modulation <= 1.0))
      bad("min_modulation", "must be in (0, 1]", str(o.min_modulation));
  }
  if (kind == PatternKind::kLineShift) {
    if (o.line_step < 1 || o.period % o.line_step != 0 || o.period / o.line_step < 3)
      bad("line_step",
          "must divide time.period (" + std::to_string(o.period) + ") into >= 3 frames",
          std::to_string(o.line_step));
  }
}

// ---- binary, gray ----

class StripePattern final : public Pattern {
 public:
  StripePattern(PatternKind kind, const PatternOptions& o) : kind_(kind), o_(o) {
    int frame = 2;
    for (CodedAxes axis : axis_list(o.axes)) {
      Axis a;
      a.axis = axis;
      a.extent = extent_of(axis, o);
      const int full = bits_for(a.extent);
      const int b = o.time.bits == 0 ? full : std::min(o.time.bits, full);
      a.stripe = 1 << (full - b);
      a.stripes = (a.extent + a.stripe - 1) / a.stripe;
      a.block = BitBlock{frame, b, o.time.inverse};
      frame += a.block.frames();
      axes_.push_back(a);
    }
    frames_ = frame;
  }

  PatternKind kind() const override { return kind_; }
  PatternTraits traits() const override {
    PatternTraits t;
    t.axes = o_.axes;
    t.frames = frames_;
    for (const Axis& a : axes_)
      (a.axis == CodedAxes::kRows ? t.code_width_v : t.code_width_u) = a.stripe;
    t.dense = o_.time.edges == EdgeMethod::kNone;
    return t;
  }

  std::vector<cv::Mat> generate() const override {
    std::vector<cv::Mat> out = {uniform_frame(o_, 255), uniform_frame(o_, 0)};
    for (const Axis& a : axes_)
      append_bit_frames(out, a.axis, o_, a.block.bits, a.block.inverse,
                        [&](int i) { return word_of(i / a.stripe); });
    return out;
  }

  DecodedMap decode(const std::vector<cv::Mat>& frames) const override {
    check_frames(frames, frames_, false, to_string(kind_));
    const std::vector<cv::Mat> grey = grey_frames(frames);
    const cv::Size size = grey[0].size();
    const References refs = references(grey[0], grey[1]);
    AxisMap dense[2] = {empty_axis_map(size), empty_axis_map(size)};
    AxisMap sparse[2] = {empty_axis_map(size), empty_axis_map(size)};
    for (const Axis& a : axes_) {
      const int slot = a.axis == CodedAxes::kRows ? 1 : 0;
      const Words w = read_words(grey, refs, a.block);
      // Codeword per pixel, -1 where shadowed or outside the code (edges use these unrefused by
      // the bit margin: the pixels next to an edge have a weak bit by nature).
      cv::Mat code(size, CV_32S, cv::Scalar(-1));
      const int n = size.area();
      const float* contrast = refs.contrast.ptr<float>();
      const int* word = w.word.ptr<int>();
      const float* margin = w.margin.ptr<float>();
      int* c = code.ptr<int>();
      double* coord = dense[slot].coord.ptr<double>();
      double* conf = dense[slot].confidence.ptr<double>();
      for (int p = 0; p < n; ++p) {
        if (!(contrast[p] >= o_.time.min_contrast) || contrast[p] <= 0.0f) continue;
        const std::uint32_t index = kind_ == PatternKind::kGray
                                        ? gray_to_binary(static_cast<std::uint32_t>(word[p]))
                                        : static_cast<std::uint32_t>(word[p]);
        if (index >= static_cast<std::uint32_t>(a.stripes)) continue;
        c[p] = static_cast<int>(index);
        if (margin[p] < o_.time.min_margin) continue;
        coord[p] = 0.5 * (index * a.stripe + std::min<int>((index + 1) * a.stripe, a.extent));
        conf[p] = std::min(1.0, static_cast<double>(margin[p]));
      }
      if (o_.time.edges != EdgeMethod::kNone) sparse[slot] = locate_edges(a, grey, refs, code);
    }
    if (o_.time.edges == EdgeMethod::kNone) return combine_dense(o_.axes, dense[0], dense[1], size);
    return combine_sparse(o_.axes, sparse[0], sparse[1], dense[0], dense[1], size);
  }

 private:
  struct Axis {
    CodedAxes axis = CodedAxes::kColumns;
    int extent = 0;
    int stripe = 1;   // projector pixels per codeword
    int stripes = 0;  // codewords
    BitBlock block;
  };
  struct Edge {
    double at;        // position along the camera line (pixel centres at t + 0.5)
    double boundary;  // projector coordinate of the stripe boundary
    int pixel;        // camera pixel (along the line) that contains it
    double confidence;
  };

  std::uint32_t word_of(int index) const {
    const auto i = static_cast<std::uint32_t>(index);
    return kind_ == PatternKind::kGray ? binary_to_gray(i) : i;
  }

  // Trobina's edges along camera lines (rows for the column code, columns for the row code):
  // between two neighbouring pixels whose codewords are consecutive (c, c + 1), the zero of the
  // signal of the bit that changes there (binary: the finest bit; gray: the one bit that
  // differs), by linear interpolation of the signal between the two pixel centres, is the
  // projector boundary (c + 1) * stripe. It is given at the camera pixel containing it, moved to
  // that pixel's centre along the local slope du_p / dt from the neighbouring boundaries of the
  // same line (central difference of the previous and next boundary when both are adjacent
  // stripes' boundaries, else the one that is); an edge without such a neighbour is dropped.
  AxisMap locate_edges(const Axis& a, const std::vector<cv::Mat>& grey, const References& refs,
                       const cv::Mat& code) const {
    const cv::Size size = code.size();
    AxisMap out = empty_axis_map(size);
    const bool along_rows = a.axis != CodedAxes::kRows;
    const int lines = along_rows ? size.height : size.width;
    const int length = along_rows ? size.width : size.height;
    const int step = along_rows ? 1 : size.width;
    const int* c = code.ptr<int>();
    const float* contrast = refs.contrast.ptr<float>();
    double* coord = out.coord.ptr<double>();
    double* conf = out.confidence.ptr<double>();
    std::vector<BitSignal> signals;
    for (int j = 0; j < a.block.bits; ++j) {
      BitSignal s = bit_signal(grey, refs, a.block, j);
      if (o_.time.edges == EdgeMethod::kThreshold) s.inverse = nullptr;
      signals.push_back(s);
    }
    std::vector<Edge> edges;
    for (int line = 0; line < lines; ++line) {
      const int first = along_rows ? line * size.width : line;
      edges.clear();
      for (int t = 0; t + 1 < length; ++t) {
        const int p0 = first + t * step, p1 = p0 + step;
        if (c[p0] < 0 || c[p1] < 0 || std::abs(c[p0] - c[p1]) != 1) continue;
        const auto lo = static_cast<std::uint32_t>(std::min(c[p0], c[p1]));
        const int shift =
            kind_ == PatternKind::kGray ? std::countr_zero(word_of(lo) ^ word_of(lo + 1)) : 0;
        const BitSignal& s = signals[a.block.bits - 1 - shift];
        const double d0 = s.at(p0), d1 = s.at(p1);
        if ((d0 > 0.0) == (d1 > 0.0) || d0 == d1) continue;
        const double swing = s.swing(0.5f * (contrast[p0] + contrast[p1]));
        const double confidence = swing > 0.0 ? std::abs(d0 - d1) / (2.0 * swing) : 0.0;
        if (confidence < o_.time.min_margin) continue;
        const double at = t + 0.5 + d0 / (d0 - d1);
        edges.push_back({at, static_cast<double>((lo + 1) * a.stripe),
                         std::min(static_cast<int>(std::floor(at)), t + 1),
                         std::min(1.0, confidence)});
      }
      for (std::size_t k = 0; k < edges.size(); ++k) {
        const Edge& e = edges[k];
        const auto adjacent = [&](std::size_t i) {
          return std::abs(std::abs(edges[i].boundary - e.boundary) - a.stripe) < 0.5;
        };
        const bool before = k > 0 && adjacent(k - 1);
        const bool after = k + 1 < edges.size() && adjacent(k + 1);
        if (!before && !after) continue;
        const Edge& e0 = before ? edges[k - 1] : e;
        const Edge& e1 = after ? edges[k + 1] : e;
        if (before && after && (e1.boundary - e.boundary) * (e.boundary - e0.boundary) <= 0.0)
          continue;  // not monotonic: a fold or an occlusion
        const double slope = (e1.boundary - e0.boundary) / (e1.at - e0.at);
        const int p = first + e.pixel * step;
        const double offset = e.pixel + 0.5 - e.at;
        if (!std::isnan(coord[p])) {
          // Two edges in one pixel (stripes narrower than a camera pixel): keep the nearer.
          const double previous = std::abs(coord[p] - e.boundary) / std::abs(slope);
          if (previous <= std::abs(offset)) continue;
        }
        coord[p] = e.boundary + slope * offset;
        conf[p] = e.confidence;
      }
    }
    return out;
  }

  PatternKind kind_;
  PatternOptions o_;
  std::vector<Axis> axes_;
  int frames_ = 0;
};

// ---- opencv_gray ----

class OpencvGrayPattern final : public Pattern {
 public:
  explicit OpencvGrayPattern(const PatternOptions& o)
      : o_(o), column_bits_(bits_for(o.width)), row_bits_(bits_for(o.height)) {}

  PatternKind kind() const override { return PatternKind::kOpencvGray; }
  PatternTraits traits() const override {
    PatternTraits t;
    t.axes = CodedAxes::kBoth;
    t.frames = frames();
    return t;
  }

  // OpenCV's order: for each column Gray bit, MSB first, the pattern (255 where the bit is 1)
  // then its inverse; the same for rows; then white, then black.
  std::vector<cv::Mat> generate() const override {
    std::vector<cv::Mat> out;
    for (CodedAxes axis : {CodedAxes::kColumns, CodedAxes::kRows})
      append_bit_frames(out, axis, o_, axis == CodedAxes::kRows ? row_bits_ : column_bits_, true,
                        [](int i) { return binary_to_gray(static_cast<std::uint32_t>(i)); });
    out.push_back(uniform_frame(o_, 255));
    out.push_back(uniform_frame(o_, 0));
    return out;
  }

  // OpenCV's rules (GrayCodePattern::getProjPixel and its shadow mask), own code: a pixel is
  // decoded when |white - black| > black threshold, every bit has |pattern - inverse| >= white
  // threshold (bit = pattern > inverse), and the Gray words read give x < width and y < height.
  // Colour frames are converted to grey first. Confidence: the smallest |pattern - inverse| over
  // |white - black|.
  DecodedMap decode(const std::vector<cv::Mat>& frames) const override {
    check_frames(frames, this->frames(), false, "opencv_gray");
    const std::vector<cv::Mat> grey = grey_frames(frames);
    const cv::Size size = grey[0].size();
    DecodedMap map = empty_decoded_map(size);
    const int n = size.area();
    const int nf = this->frames();
    const uchar* white = grey[nf - 2].ptr<uchar>();
    const uchar* black = grey[nf - 1].ptr<uchar>();
    std::vector<const uchar*> f(nf);
    for (int i = 0; i < nf; ++i) f[i] = grey[i].ptr<uchar>();
    const int black_threshold = o_.time.opencv_black_threshold;
    const int white_threshold = o_.time.opencv_white_threshold;
    for (int p = 0; p < n; ++p) {
      const int shade = std::abs(int(white[p]) - int(black[p]));
      if (shade <= black_threshold) continue;
      int smallest = 255;
      std::uint32_t word[2] = {0, 0};
      bool valid = true;
      for (int axis = 0, frame = 0; axis < 2 && valid; ++axis) {
        const int bits = axis == 1 ? row_bits_ : column_bits_;
        for (int j = 0; j < bits; ++j, frame += 2) {
          const int a = f[frame][p], b = f[frame + 1][p];
          const int diff = std::abs(a - b);
          if (diff < white_threshold) {
            valid = false;
            break;
          }
          smallest = std::min(smallest, diff);
          word[axis] = (word[axis] << 1) | (a > b ? 1u : 0u);
        }
      }
      if (!valid) continue;
      const std::uint32_t x = gray_to_binary(word[0]), y = gray_to_binary(word[1]);
      if (x >= static_cast<std::uint32_t>(o_.width) || y >= static_cast<std::uint32_t>(o_.height))
        continue;
      map.u.ptr<double>()[p] = x + 0.5;
      map.v.ptr<double>()[p] = y + 0.5;
      map.confidence.ptr<double>()[p] = std::min(1.0, double(smallest) / double(shade));
    }
    return map;
  }

 private:
  int frames() const { return 2 * column_bits_ + 2 * row_bits_ + 2; }
  PatternOptions o_;
  int column_bits_, row_bits_;
};

}  // namespace

namespace time_code_detail {
std::unique_ptr<Pattern> make_stripe_pattern(PatternKind kind, const PatternOptions& o) {
  return std::make_unique<StripePattern>(kind, o);
}
std::unique_ptr<Pattern> make_opencv_gray_pattern(const PatternOptions& o) {
  return std::make_unique<OpencvGrayPattern>(o);
}
}  // namespace time_code_detail

std::unique_ptr<Pattern> make_time_code_pattern(PatternKind kind, const PatternOptions& options) {
  check_options(kind, options);
  switch (kind) {
    case PatternKind::kBinary:
    case PatternKind::kGray:
      return make_stripe_pattern(kind, options);
    case PatternKind::kNaryGray:
      return make_nary_gray_pattern(options);
    case PatternKind::kGrayPhaseShift:
    case PatternKind::kLineShift:
      return make_period_pattern(kind, options);
    case PatternKind::kOpencvGray:
      return make_opencv_gray_pattern(options);
    default:
      break;
  }
  throw std::invalid_argument(std::string("pattern ") + to_string(kind) +
                              ": not a time-multiplexed kind");
}

}  // namespace slvs::inline coded
