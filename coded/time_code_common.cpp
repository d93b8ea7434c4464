// The shared pieces of the time-code patterns (time_code_internal.hpp).
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include <slvs/coded/time_code_internal.hpp>

namespace slvs::inline coded::time_code_detail {

std::vector<CodedAxes> axis_list(CodedAxes axes) {
  if (axes == CodedAxes::kBoth) return {CodedAxes::kColumns, CodedAxes::kRows};
  return {axes};
}

cv::Mat stripe_image(CodedAxes axis, const PatternOptions& o,
                     const std::function<uchar(int)>& value) {
  cv::Mat image(o.height, o.width, CV_8UC1);
  if (axis == CodedAxes::kRows) {
    for (int y = 0; y < o.height; ++y) image.row(y).setTo(value(y));
  } else {
    uchar* row = image.ptr<uchar>(0);
    for (int x = 0; x < o.width; ++x) row[x] = value(x);
    for (int y = 1; y < o.height; ++y) image.row(0).copyTo(image.row(y));
  }
  return image;
}

void append_bit_frames(std::vector<cv::Mat>& out, CodedAxes axis, const PatternOptions& o, int bits,
                       bool inverse, const std::function<std::uint32_t(int)>& word) {
  for (int j = 0; j < bits; ++j) {
    const int shift = bits - 1 - j;
    cv::Mat image =
        stripe_image(axis, o, [&](int i) -> uchar { return ((word(i) >> shift) & 1u) ? 255 : 0; });
    out.push_back(image);
    if (inverse) out.push_back(255 - image);
  }
}

std::vector<cv::Mat> grey_frames(const std::vector<cv::Mat>& frames) {
  std::vector<cv::Mat> grey(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].channels() == 3)
      cv::cvtColor(frames[i], grey[i], cv::COLOR_BGR2GRAY);
    else
      grey[i] = frames[i].isContinuous() ? frames[i] : frames[i].clone();
  }
  return grey;
}

References references(const cv::Mat& white, const cv::Mat& black) {
  References r;
  cv::Mat w, b;
  white.convertTo(w, CV_32F);
  black.convertTo(b, CV_32F);
  r.contrast = w - b;
  r.threshold = 0.5f * (w + b);
  return r;
}

Words read_words(const std::vector<cv::Mat>& grey, const References& refs, const BitBlock& block) {
  const int n = static_cast<int>(grey[0].total());
  Words out;
  out.word = cv::Mat(grey[0].size(), CV_32S, cv::Scalar(0));
  out.margin = cv::Mat(grey[0].size(), CV_32F, cv::Scalar(std::numeric_limits<float>::max()));
  int* word = out.word.ptr<int>();
  float* margin = out.margin.ptr<float>();
  const float* contrast = refs.contrast.ptr<float>();
  for (int bit = 0; bit < block.bits; ++bit) {
    const BitSignal s = bit_signal(grey, refs, block, bit);
    for (int p = 0; p < n; ++p) {
      const float d = s.at(p);
      word[p] = (word[p] << 1) | (d > 0.0f ? 1 : 0);
      const float swing = s.swing(contrast[p]);
      const float m = swing > 0.0f ? std::abs(d) / swing : 0.0f;
      if (m < margin[p]) margin[p] = m;
    }
  }
  return out;
}

BitSignal bit_signal(const std::vector<cv::Mat>& grey, const References& refs,
                     const BitBlock& block, int bit) {
  const int f = block.frame_of_bit(bit);
  return BitSignal{grey[f].ptr<uchar>(), block.inverse ? grey[f + 1].ptr<uchar>() : nullptr,
                   refs.threshold.ptr<float>()};
}

AxisMap empty_axis_map(cv::Size size) {
  return AxisMap{cv::Mat(size, CV_64F, cv::Scalar(std::numeric_limits<double>::quiet_NaN())),
                 cv::Mat(size, CV_64F, cv::Scalar(0.0))};
}

namespace {
bool has(const AxisMap& m, int p) {
  return !m.coord.empty() && !std::isnan(m.coord.ptr<double>()[p]);
}
}  // namespace

DecodedMap combine_dense(CodedAxes axes, const AxisMap& columns, const AxisMap& rows,
                         cv::Size size) {
  DecodedMap map = empty_decoded_map(size);
  const bool use_u = axes != CodedAxes::kRows, use_v = axes != CodedAxes::kColumns;
  const int n = size.area();
  double* u = map.u.ptr<double>();
  double* v = map.v.ptr<double>();
  double* c = map.confidence.ptr<double>();
  for (int p = 0; p < n; ++p) {
    if ((use_u && !has(columns, p)) || (use_v && !has(rows, p))) continue;
    double conf = 1.0;
    if (use_u) {
      u[p] = columns.coord.ptr<double>()[p];
      conf = std::min(conf, columns.confidence.ptr<double>()[p]);
    }
    if (use_v) {
      v[p] = rows.coord.ptr<double>()[p];
      conf = std::min(conf, rows.confidence.ptr<double>()[p]);
    }
    c[p] = conf;
  }
  return map;
}

DecodedMap combine_sparse(CodedAxes axes, const AxisMap& columns_sparse, const AxisMap& rows_sparse,
                          const AxisMap& columns_dense, const AxisMap& rows_dense, cv::Size size) {
  if (axes == CodedAxes::kColumns) return combine_dense(axes, columns_sparse, rows_sparse, size);
  if (axes == CodedAxes::kRows) return combine_dense(axes, columns_sparse, rows_sparse, size);
  DecodedMap map = empty_decoded_map(size);
  const int n = size.area();
  for (int p = 0; p < n; ++p) {
    const bool cs = has(columns_sparse, p), rs = has(rows_sparse, p);
    const AxisMap* cu = cs ? &columns_sparse : &columns_dense;
    const AxisMap* rv = rs ? &rows_sparse : &rows_dense;
    if (!(cs || rs) || !has(*cu, p) || !has(*rv, p)) continue;
    map.u.ptr<double>()[p] = cu->coord.ptr<double>()[p];
    map.v.ptr<double>()[p] = rv->coord.ptr<double>()[p];
    map.confidence.ptr<double>()[p] =
        std::min(cu->confidence.ptr<double>()[p], rv->confidence.ptr<double>()[p]);
  }
  return map;
}

}  // namespace slvs::inline coded::time_code_detail
