// M-array construction by seeded depth-first search (marray.hpp).
#include <slvs/coded/marray.hpp>

#include <algorithm>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

namespace slvs::inline coded {

std::int64_t marray_code_of(const std::vector<int>& symbols, int k) {
  std::int64_t code = 0;
  for (auto it = symbols.rbegin(); it != symbols.rend(); ++it) code = code * k + *it;
  return code;
}

std::int64_t marray_window_code(const MArray& array, int r, int c) {
  std::vector<int> symbols;
  for (int i = 0; i < array.window; ++i)
    for (int j = 0; j < array.window; ++j) symbols.push_back(array.at(r + i, c + j));
  return marray_code_of(symbols, array.symbols);
}

int marray_code_distance(std::int64_t a, std::int64_t b, int k, int window) {
  int distance = 0;
  for (int i = 0; i < window * window; ++i) {
    if (a % k != b % k) ++distance;
    a /= k;
    b /= k;
  }
  return distance;
}

MArray make_marray(int rows, int cols, int symbols, int window, int min_distance,
                   std::uint64_t seed) {
  if (window < 2 || window > 3)
    throw std::invalid_argument("one_shot.marray_window: must be 2 or 3, got " +
                                std::to_string(window));
  if (symbols < 2 || symbols > 8)
    throw std::invalid_argument("one_shot.marray_colours: must be in 2..8, got " +
                                std::to_string(symbols));
  if (min_distance < 1 || min_distance > 2)
    throw std::invalid_argument("one_shot.marray_min_distance: must be 1 or 2, got " +
                                std::to_string(min_distance));
  if (rows < window || cols < window)
    throw std::invalid_argument("marray: the grid (" + std::to_string(cols) + "x" +
                                std::to_string(rows) + " spots) is smaller than one window");
  const int cells_per_window = window * window;
  std::int64_t code_count = 1;
  for (int i = 0; i < cells_per_window; ++i) code_count *= symbols;
  // Window codes placed so far (the occupancy of the code space).
  std::vector<std::uint8_t> used(static_cast<std::size_t>(code_count), 0);
  std::vector<std::int64_t> powers(static_cast<std::size_t>(cells_per_window), 1);
  for (int i = 1; i < cells_per_window; ++i) powers[i] = powers[i - 1] * symbols;

  MArray array{rows, cols, symbols, window,
               std::vector<int>(static_cast<std::size_t>(rows * cols), -1)};
  const int n = rows * cols;
  std::mt19937_64 rng(seed);
  // Per cell: the shuffled symbol order and how far along it the search is.
  std::vector<std::vector<int>> order(static_cast<std::size_t>(n));
  std::vector<int> tried(static_cast<std::size_t>(n), 0);
  std::vector<std::int64_t> placed(static_cast<std::size_t>(n), -1);  // code completed by the cell

  // Is `code` at distance >= min_distance from every placed code?
  auto free_code = [&](std::int64_t code) {
    if (used[static_cast<std::size_t>(code)]) return false;
    if (min_distance < 2) return true;
    for (int i = 0; i < cells_per_window; ++i) {
      const int digit = static_cast<int>((code / powers[i]) % symbols);
      for (int s = 0; s < symbols; ++s) {
        if (s == digit) continue;
        if (used[static_cast<std::size_t>(code + (s - digit) * powers[i])]) return false;
      }
    }
    return true;
  };
  auto completed_code = [&](int cell) -> std::int64_t {
    const int r = cell / cols, c = cell % cols;
    if (r < window - 1 || c < window - 1) return -1;
    return marray_window_code(array, r - window + 1, c - window + 1);
  };

  const long long step_budget = 200LL * n + 100000;
  long long steps = 0;
  int cell = 0;
  while (cell < n) {
    if (++steps > step_budget)
      throw std::invalid_argument(
          "marray: no array found for " + std::to_string(cols) + "x" + std::to_string(rows) +
          " spots, " + std::to_string(symbols) + " colours, window " + std::to_string(window) +
          ", distance " + std::to_string(min_distance) +
          " (raise one_shot.marray_colours or one_shot.marray_spacing, or lower "
          "one_shot.marray_min_distance)");
    auto& cell_order = order[static_cast<std::size_t>(cell)];
    if (cell_order.empty()) {
      cell_order.resize(static_cast<std::size_t>(symbols));
      std::iota(cell_order.begin(), cell_order.end(), 0);
      std::shuffle(cell_order.begin(), cell_order.end(), rng);
      tried[static_cast<std::size_t>(cell)] = 0;
    }
    bool accepted = false;
    while (tried[static_cast<std::size_t>(cell)] < symbols) {
      array.cells[static_cast<std::size_t>(cell)] =
          cell_order[tried[static_cast<std::size_t>(cell)]++];
      const std::int64_t code = completed_code(cell);
      if (code < 0 || free_code(code)) {
        if (code >= 0) used[static_cast<std::size_t>(code)] = 1;
        placed[static_cast<std::size_t>(cell)] = code;
        accepted = true;
        break;
      }
    }
    if (accepted) {
      ++cell;
      continue;
    }
    // Dead end: forget this cell and undo the previous one.
    array.cells[static_cast<std::size_t>(cell)] = -1;
    cell_order.clear();
    if (cell == 0) break;
    --cell;
    const std::int64_t code = placed[static_cast<std::size_t>(cell)];
    if (code >= 0) used[static_cast<std::size_t>(code)] = 0;
    placed[static_cast<std::size_t>(cell)] = -1;
  }
  if (cell < n)
    throw std::invalid_argument("marray: no array exists for these options (search exhausted)");
  return array;
}

}  // namespace slvs::inline coded
