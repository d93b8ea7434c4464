// draw_detections (detect.hpp): an annotated copy of a frame.
#include <slvs/vision/detect.hpp>

#include <opencv2/imgproc.hpp>

namespace slvs::inline vision {

cv::Mat draw_detections(const cv::Mat& image, const std::vector<EpipolarSegment>& segments,
                        const DetectionResult& detection, const std::vector<Eigen::Vector2d>* truth,
                        int scale) {
  if (image.type() != CV_8UC1) throw std::invalid_argument("draw_detections: needs CV_8UC1");
  scale = std::clamp(scale, 1, 8);
  cv::Mat grey, out;
  cv::resize(image, grey, cv::Size(), scale, scale, cv::INTER_NEAREST);
  cv::cvtColor(grey, out, cv::COLOR_GRAY2BGR);
  constexpr int kShift = 4;
  const double f = double(1 << kShift);
  // Continuous pixel coordinate u (pixel i covers [i, i+1)) -> upscaled, OpenCV centre convention.
  auto pt = [&](const Eigen::Vector2d& p) {
    return cv::Point(int(std::lround((p.x() * scale - 0.5) * f)),
                     int(std::lround((p.y() * scale - 0.5) * f)));
  };
  const cv::Scalar seg_color(120, 120, 0);
  for (const auto& s : segments)
    for (std::size_t i = 1; i < s.polyline.size(); ++i)
      cv::line(out, pt(s.polyline[i - 1]), pt(s.polyline[i]), seg_color, 1, cv::LINE_AA, kShift);
  for (const auto& r : detection.rejected) {
    const cv::Rect b = r.blob.box;
    cv::rectangle(out, cv::Rect(b.x * scale, b.y * scale, b.width * scale, b.height * scale),
                  cv::Scalar(0, 0, 255), 1);
    cv::putText(out, to_string(r.reason), cv::Point((b.x + b.width) * scale + 3, b.y * scale),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
  }
  if (truth)
    for (const auto& t : *truth) {
      const cv::Point c = pt(t);
      const int a = int(3 * f);
      cv::line(out, c - cv::Point(a, 0), c + cv::Point(a, 0), cv::Scalar(255, 128, 0), 1,
               cv::LINE_AA, kShift);
      cv::line(out, c - cv::Point(0, a), c + cv::Point(0, a), cv::Scalar(255, 128, 0), 1,
               cv::LINE_AA, kShift);
    }
  for (std::size_t k = 0; k < detection.lasers.size(); ++k) {
    const LaserDetection& d = detection.lasers[k];
    cv::Scalar color(0, 200, 0);
    if (d.status == DetectionStatus::kAmbiguous) color = cv::Scalar(0, 140, 255);
    if (d.status == DetectionStatus::kCutByBorder) color = cv::Scalar(255, 0, 255);
    if (d.status == DetectionStatus::kSaturated) color = cv::Scalar(0, 255, 255);
    if (d.status == DetectionStatus::kMissing) color = cv::Scalar(0, 0, 255);
    const std::string label = std::to_string(k + 1) + " " + to_string(d.status);
    Eigen::Vector2d anchor;
    if (d.pixel) {
      anchor = *d.pixel;
      cv::circle(out, pt(anchor), int(6 * scale * f / 2), color, 1, cv::LINE_AA, kShift);
    } else if (!segments[k].polyline.empty()) {
      anchor = segments[k].polyline.front();
    } else {
      continue;
    }
    cv::Point text(int(anchor.x() * scale) + 4 * scale, int(anchor.y() * scale) - 4 * scale);
    text.x = std::clamp(text.x, 0, out.cols - 90);
    text.y = std::clamp(text.y, 12, out.rows - 4);
    cv::putText(out, label, text, cv::FONT_HERSHEY_SIMPLEX, 0.45, color, 1, cv::LINE_AA);
  }
  return out;
}

}  // namespace slvs::inline vision
