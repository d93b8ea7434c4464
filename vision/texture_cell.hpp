// Bilinear lookup of a texture repeated over the world plane, shared by the laser renderer
// (vision/render.hpp) and the pattern renderer (coded/pattern_render.hpp).
//
// Texel (i, j) of a texture of `scale` metres per texel has its centre at world
// ((i + 1/2) scale, (j + 1/2) scale); the texture repeats in both directions. A world point
// (x_w, y_w) lies in the cell of the four texel centres around it: columns x0, x1 = x0 + 1 and
// rows y0, y1 = y0 + 1 (wrapped), with weights ax, ay in [0, 1) towards x1 and y1.
#pragma once

#include <cmath>
#include <opencv2/core.hpp>

namespace slvs::inline vision {

struct TexelCell {
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  double ax = 0.0, ay = 0.0;
};

inline TexelCell texel_cell(const cv::Mat& texture, double scale, double x_w, double y_w) {
  const double tx = x_w / scale - 0.5, ty = y_w / scale - 0.5;
  const double fx = std::floor(tx), fy = std::floor(ty);
  auto wrap = [](long v, int n) { return int(((v % n) + n) % n); };
  TexelCell c;
  c.ax = tx - fx, c.ay = ty - fy;
  c.x0 = wrap(long(fx), texture.cols), c.x1 = wrap(long(fx) + 1, texture.cols);
  c.y0 = wrap(long(fy), texture.rows), c.y1 = wrap(long(fy) + 1, texture.rows);
  return c;
}

}  // namespace slvs::inline vision
