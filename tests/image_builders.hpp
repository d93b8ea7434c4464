// Synthetic image content shared by the vision tests: a Gaussian blob painted onto a grey frame at
// a continuous pixel position (a spot that the renderer did not draw).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

namespace slvs::testing {

// Adds a Gaussian blob (sigma px, amplitude grey levels) at a continuous pixel position of an
// 8-bit grey image, saturating at 255.
inline void paint_blob(cv::Mat& image, const Eigen::Vector2d& c, double sigma, double amplitude) {
  const int r = int(std::ceil(4 * sigma)) + 1;
  for (int y = int(c.y()) - r; y <= int(c.y()) + r; ++y)
    for (int x = int(c.x()) - r; x <= int(c.x()) + r; ++x) {
      if (x < 0 || y < 0 || x >= image.cols || y >= image.rows) continue;
      const double dx = x + 0.5 - c.x(), dy = y + 0.5 - c.y();
      const double v = image.at<unsigned char>(y, x) +
                       amplitude * std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
      image.at<unsigned char>(y, x) = static_cast<unsigned char>(std::min(255.0, v + 0.5));
    }
}

}  // namespace slvs::testing
