// The options of the coded structured-light patterns (coded/pattern.hpp), as plain data: the
// [scan] table of a scenario holds them (keys of the same names: scan.period, scan.stripe_width,
// ...), and coded/ reads them. Each family's header states how its decoders use them:
// coded/time_code.hpp (binary, gray, nary_gray, gray_phase_shift, line_shift, opencv_gray) and
// coded/one_shot.hpp (debruijn_stripes, marray, pages_debruijn, grey_ramp, rainbow).
//
// The decoders' radiometric calibration (TimeCodeOptions::crosstalk and projector_gamma,
// OneShotOptions::gamma) is not a key of its own: a scan takes it from [scan] crosstalk and gamma,
// the radiometry it renders with (a calibrated projector-camera pair).
#pragma once

#include <array>

#include <slvs/model/enum_names.hpp>

namespace slvs::inline scenario {

// ---- Time-multiplexed patterns ------------------------------------------------------------------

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

// ---- One-shot patterns and direct codes ----------------------------------------------------

struct OneShotOptions {
  // ---- Stripes (debruijn_stripes, pages_debruijn) ----
  // Stripe width in projector pixels, >= 2 (>= 4 for pages_debruijn); 0: the widest stripes for
  // which the whole sequence (k^n transitions, k^n + 1 stripes) fits the projector width (at
  // least 2).
  int stripe_width = 0;
  // debruijn_stripes: symbols of the transition alphabet (2..5; Zhang et al. use 5: the binary
  // colour changes of one or two channels, never red and green together) and the window order n
  // (2..6, k^n <= 4096).
  int debruijn_symbols = 5;
  int debruijn_order = 3;
  // pages_debruijn: hues of the stripes (3..6, from red, green, blue, yellow, cyan, magenta), the
  // order of the De Bruijn sequence of hue steps (over hues - 1 symbols), and the luminance of a
  // stripe at its borders relative to its centre (0.2..0.8).
  int pages_hues = 4;
  int pages_order = 4;
  double pages_border_level = 0.5;

  // ---- M-array (marray) ----
  int marray_spacing = 16;        // spot pitch in projector pixels, >= 6
  int marray_colours = 4;         // 2..6 (red, green, blue, yellow, cyan, magenta)
  int marray_window = 3;          // window side, 2..3
  int marray_min_distance = 2;    // Hamming distance between any two windows, 1..2
  double marray_spot_radius = 0;  // spot radius in projector pixels; 0: 0.3 x spacing
  long marray_seed = 1;

  // ---- Direct codes (grey_ramp, rainbow) ----
  // The projector-camera response, known by calibration: captured = albedo x (value / 255)^gamma
  // (value: the pattern's 8-bit level), in (0.2, 5].
  double gamma = 1.0;
  bool grey_ramp_black_frame = false;    // grey_ramp: a third, black frame removes ambient light
  bool rainbow_white_reference = false;  // rainbow: a second, white frame cancels the albedo

  // ---- Decoding (every kind) ----
  // A pixel (or feature) whose signal is below this many grey levels is not decoded, 1..254.
  double min_signal = 20.0;
};

}  // namespace slvs::inline scenario
