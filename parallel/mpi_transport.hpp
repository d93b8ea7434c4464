// Strings between MPI ranks (internal to parallel/; only with SLVS_HAVE_MPI).
#pragma once

#ifdef SLVS_HAVE_MPI
#include <string>

namespace slvs::inline parallel {

// s on every rank becomes root's.
void bcast_string(std::string& s, int root);

// Every rank: throws AnalysisError when `error` (meaningful on the root) is not empty.
void bcast_error(std::string error);

}  // namespace slvs::inline parallel
#endif
