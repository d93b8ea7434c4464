#include <slvs/coded/gray_code.hpp>

namespace slvs::inline coded {

int bits_for(int n) {
  int bits = 0;
  while ((1LL << bits) < n) ++bits;
  return bits;
}

// Digit i of the word (MSB first) is the digit of b, complemented (base - 1 - x) when an odd
// number of the preceding word digits are odd (each odd digit reverses the rest of the listing).
std::vector<int> nary_gray_digits(int value, int base, int digits) {
  std::vector<int> plain(digits);
  for (int i = digits - 1; i >= 0; --i) {
    plain[i] = value % base;
    value /= base;
  }
  std::vector<int> word(digits);
  bool reversed = false;
  for (int i = 0; i < digits; ++i) {
    word[i] = reversed ? base - 1 - plain[i] : plain[i];
    if (word[i] % 2 == 1) reversed = !reversed;
  }
  return word;
}

int nary_gray_value(const std::vector<int>& digits, int base) {
  int value = 0;
  bool reversed = false;
  for (int g : digits) {
    value = value * base + (reversed ? base - 1 - g : g);
    if (g % 2 == 1) reversed = !reversed;
  }
  return value;
}

}  // namespace slvs::inline coded
