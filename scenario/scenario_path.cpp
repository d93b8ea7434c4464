#include <slvs/scenario/scenario_path.hpp>

#include <cctype>
#include <charconv>

#include <slvs/scenario/scenario_text.hpp>

namespace slvs::inline scenario {

std::vector<PathSegment> parse_key_path(std::string_view key, const std::string& context) {
  auto bad = [&](const std::string& why) {
    fail(context, "invalid key " + quote(key) + ": " + why);
  };
  std::vector<PathSegment> path;
  std::size_t i = 0;
  if (key.empty()) bad("empty key");
  while (true) {
    PathSegment segment;
    while (i < key.size() &&
           (std::isalnum(static_cast<unsigned char>(key[i])) || key[i] == '_' || key[i] == '-')) {
      segment.name += key[i++];
    }
    if (segment.name.empty()) bad("empty or invalid name at position " + std::to_string(i));
    while (i < key.size() && key[i] == '[') {
      const std::size_t close = key.find(']', i);
      if (close == std::string_view::npos) bad("missing ']'");
      const std::string_view digits = key.substr(i + 1, close - i - 1);
      std::size_t index = 0;
      const auto result = std::from_chars(digits.data(), digits.data() + digits.size(), index);
      if (digits.empty() || result.ec != std::errc() ||
          result.ptr != digits.data() + digits.size()) {
        bad("index " + quote(digits) + " is not a non-negative integer");
      }
      segment.indices.push_back(index);
      i = close + 1;
    }
    path.push_back(std::move(segment));
    if (i == key.size()) break;
    if (key[i] != '.') bad("unexpected character '" + std::string(1, key[i]) + "'");
    ++i;
  }
  return path;
}

}  // namespace slvs::inline scenario
