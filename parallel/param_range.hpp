// Parameter ranges of the point analyses (--param, --grid) and the points they span: grids and
// Monte Carlo samples, each point a pure function of its index.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace slvs::inline parallel {

// One --param / --grid value: "KEY=LO:HI:N" (a grid of N values from LO to HI inclusive) or
// "KEY=LO:HI" (a box for Monte Carlo sampling, count = 0).
struct ParamRange {
  std::string key;
  double lo = 0.0;
  double hi = 0.0;
  int count = 0;  // 0: no count given
};

// Parses "KEY=LO:HI:N" or "KEY=LO:HI". LO, HI finite numbers with LO <= HI, N an integer >= 1.
// count_required: "KEY=LO:HI" is an error. Throws AnalysisError "<option> <text>: <why>".
ParamRange parse_param_range(std::string_view text, std::string_view option, bool count_required);

// Grid value k of r (0 <= k < count): LO for k = 0, HI for k = count - 1 (count > 1), else
// LO + (HI - LO) k / (count - 1). count = 1 gives LO.
double grid_value(const ParamRange& r, int k);

// Indices along each axis of point `index` of the Cartesian product of axes of the given sizes,
// the last axis varying fastest (row-major).
std::vector<int> grid_indices(std::span<const int> counts, std::size_t index);

// Number of points of the Cartesian product (throws AnalysisError above 2^40).
std::size_t grid_size(std::span<const int> counts);

// Point `index` of a Monte Carlo run: value j = lo_j + (hi_j - lo_j) u, u uniform on [0, 1),
// drawn from std::mt19937_64 seeded with a hash of (seed, index): the same whatever the order,
// thread or process that draws it.
std::vector<double> monte_carlo_values(std::span<const ParamRange> boxes, std::uint64_t seed,
                                       std::size_t index);

}  // namespace slvs::inline parallel
