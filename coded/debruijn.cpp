// The FKM construction of De Bruijn sequences (debruijn.hpp).
#include <slvs/coded/debruijn.hpp>

#include <stdexcept>
#include <string>

namespace slvs::inline coded {

std::vector<int> de_bruijn_sequence(int k, int n) {
  if (k < 2)
    throw std::invalid_argument("de_bruijn: symbols must be >= 2, got " + std::to_string(k));
  if (n < 1) throw std::invalid_argument("de_bruijn: order must be >= 1, got " + std::to_string(n));
  long long length = 1;
  for (int i = 0; i < n; ++i) {
    length *= k;
    if (length > (1LL << 24))
      throw std::invalid_argument("de_bruijn: symbols^order must be <= 2^24");
  }
  std::vector<int> sequence;
  sequence.reserve(static_cast<std::size_t>(length));
  // a[1..n]: the current prenecklace, in lexicographic order from 0...0; its longest Lyndon
  // prefix has length p. Each Lyndon word (p dividing n) contributes a[1..p].
  std::vector<int> a(static_cast<std::size_t>(n) + 1, 0);
  int p = 1;
  while (true) {
    if (n % p == 0)
      for (int i = 1; i <= p; ++i) sequence.push_back(a[static_cast<std::size_t>(i)]);
    // The next prenecklace: increment the last symbol below k - 1, then repeat the prefix.
    int i = n;
    while (i >= 1 && a[static_cast<std::size_t>(i)] == k - 1) --i;
    if (i == 0) break;
    ++a[static_cast<std::size_t>(i)];
    for (int j = i + 1; j <= n; ++j)
      a[static_cast<std::size_t>(j)] = a[static_cast<std::size_t>(j - i)];
    p = i;
  }
  return sequence;
}

}  // namespace slvs::inline coded
