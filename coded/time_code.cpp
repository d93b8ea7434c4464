// PLACEHOLDER: replaced by the time-code implementation.
#include <slvs/coded/time_code.hpp>

#include <stdexcept>

namespace slvs::inline coded {
std::unique_ptr<Pattern> make_time_code_pattern(PatternKind kind, const PatternOptions&) {
  throw std::invalid_argument(std::string("pattern ") + to_string(kind) + ": not built yet");
}
}  // namespace slvs::inline coded
