// Time-multiplexed patterns: binary, gray, nary_gray, gray_phase_shift, line_shift, opencv_gray.
// Options: TimeCodeOptions (scenario/scan_options.hpp; the [scan] keys of the same names).
// Coordinates and refusals: pattern.hpp.
//
// Frame orders (every kind but opencv_gray): a white frame (255) and a black frame (0) first
// (shadow mask: white - black < min_contrast is refused; per-pixel threshold (white + black) / 2;
// reflectance), then for each coded axis, columns first:
//   binary, gray   one frame per bit, MSB first (each followed by its inverse when
//                  time.inverse); bit b of the word of projector pixel i is the frame's value
//                  (255 or 0) at i. The word is c (binary) or c ^ (c >> 1) (gray) of the stripe
//                  c = floor(i / s), s = 2^(full - bits) the stripe width (full = ceil(log2 W)).
//                  Decoded: the centre of stripe c. With time.edges, sparse: see below.
//   nary_gray      one colour frame per digit of the n-ary Gray word (n = levels^3 colours) of i,
//                  MSB first (ceil(log_n W) frames); decoded: i + 0.5.
//   gray_phase_shift  bits_for(2 K) Gray frames of floor(2 i / P) (K = ceil(W / P) periods; the
//                  last bit, stripes P / 2 wide, is the complementary bit), then N phase frames
//                  I_f = 127.5 + 127.5 cos(2 pi u / P + 2 pi f / N) at pixel centres u = i + 0.5.
//                  Decoded: u = P (k + phi / 2 pi), the period k from the Gray word corrected by
//                  the phase (time_code_internal.hpp, period_index). Sub-pixel, dense.
//   line_shift     the same Gray frames, then P / line_step frames of lines line_step wide, frame
//                  f lit where (i mod P) / line_step == f. Decoded: the temporal peak of the
//                  pixel over the line frames (centroid of the peak and its cyclic neighbours
//                  less black), u = P k + (f + 1/2 + offset) line_step. Sub-pixel.
// opencv_gray: OpenCV's GrayCodePattern::generate() (column Gray bits MSB first, each followed by
// its inverse, then the row bits), then white, then black; decoded by OpenCV's rules.
//
// Edges (binary, gray; time.edges): along camera rows (column code) and columns (row code), the
// boundary between the consecutive stripes c and c + 1, projector coordinate (c + 1) s, is
// located at the zero crossing of pattern - inverse (positive_negative) or pattern - (white +
// black) / 2 (threshold) of the bit that changes there, linearly interpolated between two pixel
// centres; it is given at the camera pixel containing it, carried to that pixel's centre along
// the local slope (from the neighbouring boundaries of the same camera line). With both axes a
// pixel holding a column edge takes v from the dense row code and vice versa.
#pragma once

#include <memory>

#include <slvs/coded/pattern.hpp>

namespace slvs::inline coded {

// The pattern of a time-multiplexed kind (options already checked by make_pattern for the
// projector size; the family's own options are checked here). Throws std::invalid_argument.
std::unique_ptr<Pattern> make_time_code_pattern(PatternKind kind, const PatternOptions& options);

}  // namespace slvs::inline coded
