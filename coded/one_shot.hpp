// One-shot patterns (debruijn_stripes, marray, pages_debruijn) and direct codes (grey_ramp,
// rainbow).
#pragma once

#include <memory>

#include <slvs/coded/pattern.hpp>

namespace slvs::inline coded {

// The pattern of a one-shot or direct kind. Throws std::invalid_argument.
std::unique_ptr<Pattern> make_one_shot_pattern(PatternKind kind, const PatternOptions& options);

}  // namespace slvs::inline coded
