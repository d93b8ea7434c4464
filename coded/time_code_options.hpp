// Options of the time-multiplexed patterns (binary, gray, nary_gray, gray_phase_shift, line_shift,
// opencv_gray): coded/time_code.hpp.
#pragma once

namespace slvs::inline coded {

enum class EdgeMethod {
  kNone,              // codeword per pixel, coordinate = centre of the decoded projector pixels
  kPositiveNegative,  // Trobina: intersection of the pattern and its inverse (sub-pixel edges)
  kThreshold,         // Trobina: interpolation against a per-pixel threshold (white/black mean)
};

struct TimeCodeOptions {
  // Fields added by the time-code implementation (documented there).
};

}  // namespace slvs::inline coded
