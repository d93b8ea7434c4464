// Key paths "a.b[1].c[0][2]" (internal to scenario/: key access and --set).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace slvs::inline scenario {

struct PathSegment {
  std::string name;
  std::vector<std::size_t> indices;
};

// The segments of `key`; throws ScenarioError "<context>: invalid key ..." when malformed.
std::vector<PathSegment> parse_key_path(std::string_view key, const std::string& context);

}  // namespace slvs::inline scenario
