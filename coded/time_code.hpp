// Time-multiplexed patterns: binary, gray, nary_gray, gray_phase_shift, line_shift, opencv_gray.
#pragma once

#include <memory>

#include <slvs/coded/pattern.hpp>

namespace slvs::inline coded {

// The pattern of a time-multiplexed kind (options already checked by make_pattern for the
// projector size; the family's own options are checked here). Throws std::invalid_argument.
std::unique_ptr<Pattern> make_time_code_pattern(PatternKind kind, const PatternOptions& options);

}  // namespace slvs::inline coded
