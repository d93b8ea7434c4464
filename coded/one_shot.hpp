// One-shot patterns (debruijn_stripes, marray, pages_debruijn: stripe_patterns.hpp,
// marray_pattern.hpp) and direct codes (grey_ramp, rainbow: direct_code.hpp). Their options are
// OneShotOptions (scenario/scan_options.hpp; the [scan] keys of the same names).
#pragma once

#include <memory>

#include <slvs/coded/pattern.hpp>

namespace slvs::inline coded {

// Checks the options the kind uses (std::invalid_argument naming the field, e.g.
// "one_shot.stripe_width: must be >= 2, got 1") and builds the pattern.
std::unique_ptr<Pattern> make_one_shot_pattern(PatternKind kind, const PatternOptions& options);

}  // namespace slvs::inline coded
