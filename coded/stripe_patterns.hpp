// The De Bruijn colour-stripe patterns: debruijn_stripes (Zhang, Curless & Seitz 2002) and
// pages_debruijn (our design after the thesis' description). Both are one frame of vertical
// stripes w projector pixels wide, decoded along camera rows (stripe_decode.hpp); sparse, coding
// columns.
//
// debruijn_stripes. Stripe colours are binary RGB colours (8 of them). The step from one stripe
// to the next XORs the colour with one of k masks, taken in this order: red, green, blue,
// red+blue, green+blue (never red and green together, as in the paper; k = 5 there). The
// sequence of masks is the De Bruijn sequence B(k, n) (debruijn.hpp), read linearly, so every n
// consecutive transitions identify their place; the first stripe is black. Stripes = min(k^n + 1,
// width / w); columns past the last stripe keep its colour. Features: one per stripe boundary.
//
// pages_debruijn. The published design (Pages, Salvi et al. 2005) is not available to us; this is
// our own pattern built on what is known of it: stripes whose boundaries are colour edges and
// whose centres are luminance peaks, so each stripe gives two features (its centre and its right
// boundary) with few hues. Stripe colours are taken from h hues (red, green, blue, yellow, cyan,
// magenta, the first h; default 4): stripe s + 1 has hue index (hue_s + 1 + d_s) mod h, where
// d = B(h - 1, n) (so adjacent stripes always differ; default n = 4: 81 transitions, 82
// stripes). Inside a stripe the luminance follows a raised cosine, 1 at the centre and
// `pages_border_level` at the borders: L(t) = b + (1 - b) (1 + cos 2 pi t) / 2, t in [-1/2, 1/2]
// across the stripe; the pixel value is 255 L x hue. Edges are found on the colour divided by
// its largest channel (which removes the luminance profile), peaks on the luminance.
#pragma once

#include <memory>

#include <slvs/coded/pattern.hpp>
#include <slvs/coded/stripe_decode.hpp>

namespace slvs::inline coded {

// The stripe codes (options already checked by make_pattern).
StripeCode debruijn_stripe_code(const PatternOptions& options);
StripeCode pages_stripe_code(const PatternOptions& options);

std::unique_ptr<Pattern> make_stripe_pattern(PatternKind kind, const PatternOptions& options);

}  // namespace slvs::inline coded
