// The files of a scan (scan_files.hpp).
#include <slvs/coded/scan_files.hpp>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

#include <slvs/io/csv.hpp>
#include <slvs/servo/trajectory_io.hpp>

namespace slvs::inline coded {
namespace {

std::string cell(double v) {
  return std::isfinite(v) ? format_number(v) : std::string();
}

// Hue-like colour of t in [0, 1] (OpenCV's TURBO colour map), BGR. The map is built once:
// cv::applyColorMap rebuilds it on every call (about 0.3 ms, minutes for a whole image).
cv::Vec3b colour_of(double t) {
  static const cv::Mat turbo = [] {
    cv::Mat ramp(1, 256, CV_8UC1), out;
    for (int i = 0; i < 256; ++i) ramp.at<uchar>(0, i) = static_cast<uchar>(i);
    cv::applyColorMap(ramp, out, cv::COLORMAP_TURBO);
    return out;
  }();
  return turbo.at<cv::Vec3b>(0, cv::saturate_cast<uchar>(std::clamp(t, 0.0, 1.0) * 255.0));
}

}  // namespace

std::string correspondences_csv(const ScanResult& r) {
  std::vector<std::string> columns = {"cam_col",    "cam_row", "proj_col", "proj_row",
                                      "confidence", "x",       "y",        "z"};
  const bool truth = r.summary.has_truth;
  if (truth)
    for (const char* c : {"true_proj_col", "true_proj_row", "error_mm", "wrong_code"})
      columns.push_back(c);
  std::vector<std::string> rows;
  rows.reserve(r.correspondences.size());
  for (const ScanCorrespondence& c : r.correspondences) {
    std::string row = std::to_string(c.cam_col) + ',' + std::to_string(c.cam_row) + ',' +
                      cell(c.u) + ',' + cell(c.v) + ',' + format_number(c.confidence);
    for (int i = 0; i < 3; ++i) row += ',' + (c.triangulated ? format_number(c.point(i)) : "");
    if (truth)
      row += ',' + cell(c.true_u) + ',' + cell(c.true_v) + ',' + cell(c.error_mm) + ',' +
             (c.wrong_code ? "1" : "0");
    rows.push_back(std::move(row));
  }
  return csv_document(columns, rows);
}

std::string points_ply(const ScanResult& r) {
  std::size_t n = 0;
  for (const ScanCorrespondence& c : r.correspondences) n += c.triangulated;
  std::ostringstream out;
  out << "ply\nformat ascii 1.0\ncomment slvs scan: camera frame, metres\nelement vertex " << n
      << "\nproperty double x\nproperty double y\nproperty double z\nproperty float "
         "confidence\nend_header\n";
  for (const ScanCorrespondence& c : r.correspondences)
    if (c.triangulated)
      out << format_number(c.point.x()) << ' ' << format_number(c.point.y()) << ' '
          << format_number(c.point.z()) << ' ' << format_number(c.confidence) << '\n';
  return out.str();
}

cv::Mat decoded_map_image(const ScanResult& r, int projector_width, int projector_height) {
  const cv::Mat& U = r.decoded.u;
  cv::Mat image(U.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  for (const ScanCorrespondence& c : r.correspondences) {
    const bool has_u = std::isfinite(c.u), has_v = std::isfinite(c.v);
    cv::Vec3b colour;
    if (has_u && has_v) {
      // u as the colour, v as brightness bands of 16 projector rows.
      colour = colour_of(c.u / projector_width);
      const double band = 0.6 + 0.4 * (std::fmod(c.v, 32.0) < 16.0);
      for (int k = 0; k < 3; ++k) colour[k] = cv::saturate_cast<uchar>(colour[k] * band);
    } else {
      colour = has_u ? colour_of(c.u / projector_width) : colour_of(c.v / projector_height);
    }
    image.at<cv::Vec3b>(c.cam_row, c.cam_col) = colour;
  }
  return image;
}

cv::Mat error_map_image(const ScanResult& r, double* scale_mm) {
  cv::Mat image(r.decoded.u.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  if (!r.summary.has_truth) return image;
  std::vector<double> errors;
  for (const ScanCorrespondence& c : r.correspondences)
    if (!c.wrong_code && std::isfinite(c.error_mm)) errors.push_back(c.error_mm);
  double top = 1.0;
  if (!errors.empty()) {
    const std::size_t k = std::min(errors.size() - 1, std::size_t(0.99 * double(errors.size())));
    std::nth_element(errors.begin(), errors.begin() + long(k), errors.end());
    top = std::max(top, errors[k]);
  }
  if (scale_mm != nullptr) *scale_mm = top;
  for (const ScanCorrespondence& c : r.correspondences) {
    cv::Vec3b colour(255, 255, 255);
    if (!c.wrong_code) {
      if (!std::isfinite(c.error_mm)) continue;
      colour = colour_of(c.error_mm / top);
    }
    image.at<cv::Vec3b>(c.cam_row, c.cam_col) = colour;
  }
  return image;
}

}  // namespace slvs::inline coded
