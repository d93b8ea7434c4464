// Internal to the time-code implementation (time_code*.cpp): the shared pieces of generation and
// decoding, and the factories of each family. Not part of the library's interface.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include <slvs/coded/pattern.hpp>

namespace slvs::inline coded::time_code_detail {

// The coded axes, columns first.
std::vector<CodedAxes> axis_list(CodedAxes axes);
inline int extent_of(CodedAxes axis, const PatternOptions& o) {
  return axis == CodedAxes::kRows ? o.height : o.width;
}

// A grey image of the projector size: pixel (x, y) = value(x) for the column axis, value(y) for
// the row axis.
cv::Mat stripe_image(CodedAxes axis, const PatternOptions& o,
                     const std::function<uchar(int)>& value);

// The bit frames of a code along `axis`: for j = 0 .. bits - 1 (MSB first), the image whose
// pixel i is 255 when bit (bits - 1 - j) of word(i) is set, else 0, appended to `out`, each
// followed by its inverse when `inverse`.
void append_bit_frames(std::vector<cv::Mat>& out, CodedAxes axis, const PatternOptions& o, int bits,
                       bool inverse, const std::function<std::uint32_t(int)>& word);

// A uniform projector image (the white and black references).
inline cv::Mat uniform_frame(const PatternOptions& o, uchar value) {
  return cv::Mat(o.height, o.width, CV_8UC1, cv::Scalar(value));
}

// Frames as continuous CV_8UC1 (colour frames converted with BGR -> grey).
std::vector<cv::Mat> grey_frames(const std::vector<cv::Mat>& frames);

// The white and black references of a decode (frames 0 and 1 of every kind but opencv_gray):
// contrast = white - black and threshold = (white + black) / 2 per pixel, CV_32F.
struct References {
  cv::Mat contrast;
  cv::Mat threshold;
};
References references(const cv::Mat& white, const cv::Mat& black);

// `bits` code frames starting at frames[first], MSB first, each followed by its inverse when
// `inverse`. At each pixel: the word read, and the smallest bit margin (pattern - inverse over
// the contrast, or pattern - threshold over half the contrast), NaN-free, in [0, inf).
struct BitBlock {
  int first = 0;
  int bits = 0;
  bool inverse = false;
  int frames() const { return inverse ? 2 * bits : bits; }
  int frame_of_bit(int bit) const { return first + (inverse ? 2 * bit : bit); }
};
struct Words {
  cv::Mat word;    // CV_32S
  cv::Mat margin;  // CV_32F: smallest bit margin
};
Words read_words(const std::vector<cv::Mat>& grey, const References& refs, const BitBlock& block);
// The signed signal of one bit at pixel index p (row-major): pattern - inverse, or pattern -
// threshold; and the contrast it swings over (contrast, or half of it).
struct BitSignal {
  const uchar* pattern;
  const uchar* inverse;  // null without inverse frames
  const float* threshold;
  float at(int p) const {
    return inverse ? float(pattern[p]) - float(inverse[p]) : float(pattern[p]) - threshold[p];
  }
  float swing(float contrast) const { return inverse ? contrast : 0.5f * contrast; }
};
BitSignal bit_signal(const std::vector<cv::Mat>& grey, const References& refs,
                     const BitBlock& block, int bit);

// One decoded axis: coordinate (CV_64F, NaN where not decoded) and confidence (CV_64F, 0 there).
struct AxisMap {
  cv::Mat coord;
  cv::Mat confidence;
};
AxisMap empty_axis_map(cv::Size size);
// The decoded map of one or two axes. Dense: a pixel is decoded when every coded axis is, with
// the smallest confidence. `sparse_*` (edges): a pixel is decoded when one axis has a located
// feature there and the other (if coded) its dense value; `dense_*` give those dense values.
DecodedMap combine_dense(CodedAxes axes, const AxisMap& columns, const AxisMap& rows,
                         cv::Size size);
DecodedMap combine_sparse(CodedAxes axes, const AxisMap& columns_sparse, const AxisMap& rows_sparse,
                          const AxisMap& columns_dense, const AxisMap& rows_dense, cv::Size size);

// The Gray code of the period index with one complementary bit (gray_phase_shift, line_shift):
// bits_for(2 K) Gray bits of floor(2 u / P) (K = ceil(extent / P) periods), MSB first.
// period_index picks k from the word k2 and the in-period fraction f in [0, 1) found by the fine
// measurement (phase or line): f < 1/4: (k2 + 1) / 2; f >= 3/4: (k2 + 1) / 2 - 1; else k2 / 2,
// so that a Gray word wrong by one near a stripe boundary never changes k (Zhang et al. 2018's
// complementary Gray code).
inline int period_index(int k2, double fraction) {
  if (fraction < 0.25) return (k2 + 1) / 2;
  if (fraction >= 0.75) return (k2 + 1) / 2 - 1;
  return k2 / 2;
}

std::unique_ptr<Pattern> make_stripe_pattern(PatternKind kind, const PatternOptions& o);
std::unique_ptr<Pattern> make_opencv_gray_pattern(const PatternOptions& o);
std::unique_ptr<Pattern> make_nary_gray_pattern(const PatternOptions& o);
std::unique_ptr<Pattern> make_period_pattern(PatternKind kind, const PatternOptions& o);

}  // namespace slvs::inline coded::time_code_detail
