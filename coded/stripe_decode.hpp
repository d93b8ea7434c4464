// Decoding of colour-stripe patterns along camera rows (debruijn_stripes, pages_debruijn).
//
// A stripe code is a sequence of vertical stripes, stripe s covering projector columns
// [s w, (s + 1) w); edge e (e = 0 .. stripes - 2) is the boundary between stripes e and e + 1, at
// projector column u_p = (e + 1) w. Along each camera row the decoder
//  1. locates colour edges: local maxima of the colour gradient sum_c |q_c(x) - q_c(x - 1)|, at
//     least min_signal / 255 where q is the colour scaled to [0, 1], at least 0.25 where q is the
//     colour divided by its largest channel (patterns whose luminance varies inside a stripe;
//     pixels darker than min_signal get q = 0), refined to sub-pixel by a parabola through three
//     samples;
//  2. drops edges whose colour changes by less than min_signal grey levels in every channel
//     (noise), then describes each edge by its normalised change of colour: per channel
//     (right_c - left_c) / max(left_c, right_c, 0.3 max(all channels)), left and right sampled at
//     the middle of the neighbouring stripes. A per-channel albedo scales left and right alike,
//     so the change (about -1, 0 or +1 per channel) does not depend on the surface colour;
//  3. matches the row's edges to the projected edges by dynamic programming: a monotonic
//     alignment whose cost is the sum over matched pairs of the squared distance between observed
//     and projected changes, plus 1 per observed edge left unmatched (spurious) and 1 per
//     projected edge skipped between two matches (missed); projected edges before the first and
//     after the last match are free (the camera sees part of the pattern);
//  4. refuses an edge unless (a) its best alignment matches it (not "spurious"), (b) its own
//     match cost is <= 0.6 (a transition that cannot be classified), and (c) every alternative
//     (the edge matched to another projected edge, or unmatched), each with the best alignment of
//     the rest of the row, costs at least 0.5 more (forward-backward DP), and (d) it belongs to a
//     run of at least `window` accepted edges, consecutive in the row and matched to consecutive
//     projected edges: a window of the De Bruijn sequence, unique by construction (fewer edges,
//     e.g. a narrow lit band whose occlusion borders look like transitions, can match wrongly);
//  5. peaks (pattern with luminance peaks at stripe centres): between two accepted edges at
//     camera columns a < b matched to consecutive projected edges e and e + 1 (stripe e + 1, its
//     width P = b - a camera pixels), the luminance y (the sum of the channels the stripe's colour
//     lights) at the pixel centres within max(P / 4, 2.5) of the middle m = (a + b) / 2 (at least
//     5 of them) is fitted by least squares with y = c0 + c1 cos(kt) + c2 sin(kt), k = 2 pi / P,
//     t = x - m: the raised cosine of the pattern (stripe_patterns.hpp), which a Gaussian blur
//     only attenuates. The peak is at x = m + atan2(c2, c1) / k, the centre of the stripe,
//     u_p = (e + 1.5) w. Every test is scale free (none depends on P): it is refused unless
//     (a) c1 > 0 (a crest, not a trough); (b) the peak-to-border contrast 2 R, R = hypot(c1, c2),
//     is at least min_signal grey levels and R / c0 at least half the pattern's own
//     (1 - b) / (1 + b), b = border_level (ambient light and blur lower it; a clipped or
//     unlit stripe falls far below); (c) |x - m| <= P / 8; (d) the standard error of the phase
//     atan2(c2, c1), from the fit's covariance and its residual RMS (at least 0.5 grey levels),
//     is at most 2 pi / 20: the peak is placed to P / 20 camera pixels, w / 20 projector pixels,
//     or better (one sigma), within the central tenth of its stripe at 3 sigma.
//     (A test on the curvature, as a Blais-Rioux step against min_signal, falls as 1 / P^2 and
//     refuses the flat tops of wide stripes.)
// A feature at camera column x_f (sub-pixel) with projector column U_f gives the camera pixel
// containing it, c = floor(x_f), the value U_f + slope (c + 0.5 - x_f), where slope = dU/dx is
// the secant through the row's previous and next accepted features (or the one neighbour there
// is); a feature with no neighbour, or a non-increasing slope, is refused. Confidence of an edge:
// min(1, margin / 2) (1 - cost / 0.6), margin and cost those of step 4; of a peak: the smaller of
// its two edges'. Where two features fall in one camera pixel, the more confident one is kept.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include <slvs/coded/pattern.hpp>

namespace slvs::inline coded {

struct StripeCode {
  int stripe_width = 8;            // w, projector pixels
  std::vector<cv::Vec3d> colours;  // per stripe, (R, G, B) in [0, 1] at the stripe's centre
  bool luminance_peaks = false;    // stripes carry a luminance peak at their centre
  double border_level = 0.5;       // luminance at a stripe's borders / at its centre (peaks)
  int window = 3;                  // transitions identifying a place (the De Bruijn order)
};

// Decodes one colour frame (CV_8UC3, BGR) of a stripe code: u_p at the camera pixels of accepted
// edges (and peaks); v NaN. `min_signal` in grey levels: darker stripes give no edges.
DecodedMap decode_stripes(const cv::Mat& frame, const StripeCode& code, double min_signal);

// The normalised change of colour from `left` to `right` (step 2 above; any common scale).
cv::Vec3d normalised_colour_change(const cv::Vec3d& left, const cv::Vec3d& right,
                                   double floor_level);

}  // namespace slvs::inline coded
