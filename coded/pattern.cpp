// make_pattern: the common checks, then the pattern's family (time_code.cpp, one_shot.cpp).
#include <slvs/coded/pattern.hpp>

#include <limits>
#include <stdexcept>

#include <slvs/coded/one_shot.hpp>
#include <slvs/coded/time_code.hpp>

namespace slvs::inline coded {

std::vector<PatternKind> all_pattern_kinds() {
  std::vector<PatternKind> kinds;
  for (std::size_t i = 0; i < names_of(PatternKind{}).size(); ++i)
    kinds.push_back(static_cast<PatternKind>(i));
  return kinds;
}

std::unique_ptr<Pattern> make_pattern(PatternKind kind, const PatternOptions& options) {
  if (options.width < 2 || options.width > 16384)
    throw std::invalid_argument("projector.width: must be in 2..16384, got " +
                                std::to_string(options.width));
  if (options.height < 2 || options.height > 16384)
    throw std::invalid_argument("projector.height: must be in 2..16384, got " +
                                std::to_string(options.height));
  switch (kind) {
    case PatternKind::kBinary:
    case PatternKind::kGray:
    case PatternKind::kNaryGray:
    case PatternKind::kGrayPhaseShift:
    case PatternKind::kLineShift:
    case PatternKind::kOpencvGray:
      return make_time_code_pattern(kind, options);
    case PatternKind::kDebruijnStripes:
    case PatternKind::kMarray:
    case PatternKind::kGreyRamp:
    case PatternKind::kRainbow:
    case PatternKind::kPagesDebruijn:
      return make_one_shot_pattern(kind, options);
  }
  throw std::invalid_argument("pattern: unknown kind");
}

DecodedMap empty_decoded_map(cv::Size camera_size) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  DecodedMap map;
  map.u = cv::Mat(camera_size, CV_64F, cv::Scalar(nan));
  map.v = cv::Mat(camera_size, CV_64F, cv::Scalar(nan));
  map.confidence = cv::Mat(camera_size, CV_64F, cv::Scalar(0.0));
  return map;
}

void check_frames(const std::vector<cv::Mat>& frames, int expected, bool colour,
                  const std::string& pattern) {
  if (static_cast<int>(frames.size()) != expected)
    throw std::invalid_argument(pattern + ": expected " + std::to_string(expected) +
                                " frames, got " + std::to_string(frames.size()));
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const cv::Mat& f = frames[i];
    if (f.empty())
      throw std::invalid_argument(pattern + ": frame " + std::to_string(i) + " is empty");
    if (f.type() != CV_8UC1 && f.type() != CV_8UC3)
      throw std::invalid_argument(pattern + ": frame " + std::to_string(i) +
                                  " is not an 8-bit grey or colour image");
    if (f.size() != frames[0].size())
      throw std::invalid_argument(pattern + ": frame " + std::to_string(i) + " is " +
                                  std::to_string(f.cols) + "x" + std::to_string(f.rows) +
                                  ", frame 0 is " + std::to_string(frames[0].cols) + "x" +
                                  std::to_string(frames[0].rows));
    if (f.type() != frames[0].type())
      throw std::invalid_argument(pattern + ": frame " + std::to_string(i) +
                                  " mixes grey and colour with frame 0");
    if (colour && f.type() != CV_8UC3)
      throw std::invalid_argument(pattern + ": a colour pattern needs colour frames (frame " +
                                  std::to_string(i) + " is grey)");
  }
}

}  // namespace slvs::inline coded
