// De Bruijn sequences: a cyclic string over k symbols in which every string of length n (a
// window) occurs exactly once as a cyclic substring; its length is k^n.
#pragma once

#include <vector>

namespace slvs::inline coded {

// The lexicographically smallest De Bruijn sequence B(k, n), symbols 0..k-1, length k^n, by the
// Fredricksen-Kessler-Maiorana construction: the concatenation, in lexicographic order, of the
// Lyndon words over k symbols whose length divides n (generated as prenecklaces, in Ruskey's
// iterative form). Throws std::invalid_argument unless k >= 2, n >= 1 and k^n <= 2^24.
std::vector<int> de_bruijn_sequence(int k, int n);

}  // namespace slvs::inline coded
