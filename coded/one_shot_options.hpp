// Options of the one-shot patterns (debruijn_stripes, marray, pages_debruijn) and of the direct
// codes (grey_ramp, rainbow): coded/one_shot.hpp.
#pragma once

namespace slvs::inline coded {

struct OneShotOptions {
  // Fields added by the one-shot implementation (documented there).
};

}  // namespace slvs::inline coded
