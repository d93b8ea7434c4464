// Options of the time-multiplexed patterns (binary, gray, nary_gray, gray_phase_shift, line_shift,
// opencv_gray): coded/time_code.hpp states the frame orders and the decoding of each.
#pragma once

#include <array>

#include <slvs/model/enum_names.hpp>

namespace slvs::inline coded {

// Sub-pixel stripe edges of binary and gray (Trobina 1995), located along camera rows for the
// column code and along camera columns for the row code.
enum class EdgeMethod {
  kNone,              // dense: each pixel's codeword, coordinate = centre of its projector stripe
  kPositiveNegative,  // zero of (pattern - inverse) between two pixels (needs `inverse`)
  kThreshold,         // zero of (pattern - (white + black) / 2) between two pixels
};
constexpr auto names_of(EdgeMethod) {
  return names_in_order<EdgeMethod>({"none", "positive_negative", "threshold"});
}

struct TimeCodeOptions {
  // ---- binary, gray (and the Gray code of the period index of gray_phase_shift, line_shift) ----
  // Bits per coded axis of binary and gray: 0 = full resolution (ceil(log2 W) for columns);
  // b > 0 codes stripes of 2^(full - b) projector pixels (the code width). An axis with fewer
  // full-resolution bits than b takes its full count.
  int bits = 0;
  // Each code frame followed by its inverse (robust bits: pattern against inverse) for binary,
  // gray and the Gray frames of gray_phase_shift and line_shift.
  bool inverse = false;
  EdgeMethod edges = EdgeMethod::kNone;  // binary and gray only

  // ---- refusals (every kind but opencv_gray) ----
  // White - black below this (grey levels; colour: every channel after crosstalk compensation)
  // is a shadow: the pixel is not decoded.
  double min_contrast = 10.0;
  // A bit (or colour channel level) whose margin to its decision threshold is below this fraction
  // of the half white-black contrast is ambiguous: the pixel is not decoded. In [0, 1).
  double min_margin = 0.2;

  // ---- nary_gray (Caspi et al. 1998) ----
  // Intensity levels per colour channel, >= 2: the alphabet has levels^3 colours.
  int levels = 2;
  // Decoder calibration, C = A K P(c) + C0 (camera colour C, crosstalk A, per-point reflectance
  // K, projector response P, ambient C0). `crosstalk` is A, row-major, in RGB order: camera
  // channel r = sum_c A[r][c] * (light of projector channel c). Must be invertible.
  std::array<double, 9> crosstalk = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  // Projector response per channel (RGB): P(c) = (c / 255)^gamma, gamma > 0.
  std::array<double, 3> projector_gamma = {1.0, 1.0, 1.0};

  // ---- gray_phase_shift, line_shift ----
  // Period in projector pixels (phase period; line spacing and Gray stripe width), even, >= 4.
  int period = 16;
  // gray_phase_shift: phase steps N >= 3.
  int phase_steps = 4;
  // gray_phase_shift: a pixel whose modulation B / A is below this is refused. In (0, 1].
  double min_modulation = 0.15;
  // line_shift: the lines (line_step projector pixels wide) move by line_step per frame;
  // period / line_step frames per axis, >= 3 (period divisible by line_step).
  int line_step = 1;

  // ---- opencv_gray: OpenCV's decoding thresholds (GrayCodePattern's defaults) ----
  // Shadow mask: |white - black| > opencv_black_threshold.
  int opencv_black_threshold = 40;
  // A bit is invalid when |pattern - inverse| < opencv_white_threshold.
  int opencv_white_threshold = 5;
};

}  // namespace slvs::inline coded
