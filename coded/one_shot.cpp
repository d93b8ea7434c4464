// PLACEHOLDER: replaced by the one-shot implementation.
#include <slvs/coded/one_shot.hpp>

#include <stdexcept>

namespace slvs::inline coded {
std::unique_ptr<Pattern> make_one_shot_pattern(PatternKind kind, const PatternOptions&) {
  throw std::invalid_argument(std::string("pattern ") + to_string(kind) + ": not built yet");
}
}  // namespace slvs::inline coded
