// Pseudo-random M-arrays: a rows x cols array of symbols 0..k-1 in which every w x w window (all
// the windows lying inside the array; the array is not periodic) is unique, and moreover at
// Hamming distance >= d from every other window (d = 2: one misread symbol never turns a window
// into another valid one, so the decoder detects it and refuses the spot).
//
// Construction: a seeded depth-first search in raster order. Each cell takes a symbol in a
// shuffled order (std::mt19937_64 seeded by `seed`); a symbol is accepted when every window it
// completes (the window whose bottom-right cell it is) is at distance >= d from every window
// placed so far; a cell with no acceptable symbol sends the search back to the previous cell.
// Deterministic for a given (rows, cols, k, w, d, seed).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace slvs::inline coded {

struct MArray {
  int rows = 0;
  int cols = 0;
  int symbols = 0;         // k
  int window = 0;          // w
  std::vector<int> cells;  // row-major, rows * cols symbols
  int at(int r, int c) const { return cells[static_cast<std::size_t>(r * cols + c)]; }
};

// Builds the array. Throws std::invalid_argument on bad sizes (rows, cols >= window; k in 2..8;
// window in 2..3; distance in 1..2) or when the search finds no array within its step budget (the
// message suggests fewer cells or more symbols).
MArray make_marray(int rows, int cols, int symbols, int window, int min_distance,
                   std::uint64_t seed);

// The code of the w x w window whose top-left cell is (r, c): sum of symbol * k^index, index in
// row-major order inside the window.
std::int64_t marray_window_code(const MArray& array, int r, int c);

// The code of w x w symbols given row-major (w * w of them).
std::int64_t marray_code_of(const std::vector<int>& symbols, int k);

// Hamming distance between two window codes (the number of differing symbols).
int marray_code_distance(std::int64_t a, std::int64_t b, int k, int window);

}  // namespace slvs::inline coded
