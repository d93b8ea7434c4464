// marray: a pseudo-random M-array of coloured spots (marray.hpp), one frame; codes both axes
// (each spot's centre: ray triangulation); sparse.
//
// Pattern. Spot (r, c) of a grid of height / s rows and width / s columns (s: the spot spacing)
// is a disc of radius rho (default 0.3 s; the pixels whose centres lie within rho) centred at
// projector ((c + 1/2) s, (r + 1/2) s), on black, in colour k of the palette red, green, blue,
// yellow, cyan, magenta (the first `marray_colours`). The array is built by make_marray (seeded
// search, every window unique and at Hamming distance >= marray_min_distance from the others).
//
// Decoding.
//  1. Spots: pixels whose largest channel exceeds max(min_signal, Otsu's threshold of the
//     largest-channel image), 8-connected components; components touching the image border or
//     of fewer than 3 pixels are dropped. Centre: the luminance-weighted centroid (sub-pixel).
//  2. Colour: the component's mean colour divided by its largest channel, classified to the
//     nearest palette colour; refused unless that distance is < 0.45 and the second nearest is
//     0.3 farther (so a strongly coloured surface makes spots unclassified, not misread).
//  3. Neighbourhood: the camera is assumed to see the grid upright (projector rows roughly along
//     camera rows, within 40 degrees). For each spot, the nearest spot to its right (direction
//     within 40 degrees of +x) and below (+y) give the local grid vectors a and b (or the
//     opposite of the left / upper ones); each cell of the w x w window is the spot nearest to its
//     predicted position (centre + i a + j b), within 0.35 min(|a|, |b|) (two cells on one spot:
//     refused).
//  4. Code: a complete, classified window is looked up in the array's table of window codes; a
//     window missing a spot, with an unclassified spot, or not in the table, is refused.
//  5. Correspondence: at the camera pixel containing the centre, the spot's projector centre
//     moved to the pixel centre through the local affine map: s [a b]^-1 (pixel centre - centre).
//     Confidence: the smallest over the window's spots of 1 - (colour distance) / 0.45.
#pragma once

#include <memory>

#include <slvs/coded/marray.hpp>
#include <slvs/coded/pattern.hpp>

namespace slvs::inline coded {

// The array of the pattern (options already checked).
MArray marray_of(const PatternOptions& options);

std::unique_ptr<Pattern> make_marray_pattern(const PatternOptions& options);

}  // namespace slvs::inline coded
