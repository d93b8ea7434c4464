// Gray codes: the reflected binary Gray code (Inokuchi) and the reflected n-ary Gray code (Caspi),
// on codewords of a fixed number of digits, most significant digit first.
#pragma once

#include <cstdint>
#include <vector>

namespace slvs::inline coded {

// Reflected binary Gray code: g = b ^ (b >> 1), and its inverse.
constexpr std::uint32_t binary_to_gray(std::uint32_t b) {
  return b ^ (b >> 1);
}
constexpr std::uint32_t gray_to_binary(std::uint32_t g) {
  std::uint32_t b = 0;
  for (; g != 0; g >>= 1) b ^= g;
  return b;
}

// ceil(log2 n) for n >= 1 (0 for n = 1): the bits that number n codewords.
int bits_for(int n);

// The reflected n-ary Gray code of `value` in `digits` base-`base` digits, most significant first
// (base >= 2, 0 <= value < base^digits): the listing of base^digits words in which consecutive
// words differ in exactly one digit, by +-1. Built by reflection: the word of b = d N + x
// (N = base^(digits-1)) is d followed by the word of x when d is even, of N - 1 - x when d is odd.
std::vector<int> nary_gray_digits(int value, int base, int digits);
// The inverse: the value whose word is `digits` (each in 0..base-1).
int nary_gray_value(const std::vector<int>& digits, int base);

}  // namespace slvs::inline coded
