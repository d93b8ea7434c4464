// Options of the one-shot patterns (debruijn_stripes, marray, pages_debruijn) and of the direct
// codes (grey_ramp, rainbow): coded/one_shot.hpp.
#pragma once

#include <cstdint>

namespace slvs::inline coded {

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
  std::uint64_t marray_seed = 1;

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

}  // namespace slvs::inline coded
