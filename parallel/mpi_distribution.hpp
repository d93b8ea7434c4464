// Dynamic distribution of a point run over MPI ranks (internal to parallel/; only with
// SLVS_HAVE_MPI). The root's main thread only dispatches (it alone calls MPI:
// MPI_THREAD_FUNNELED) while a second thread computes the root's own chunks with OpenMP. A worker
// sends a request carrying the rows of its previous chunk ("0" + rows, or "1" + an error
// message) and receives the next chunk (start position in `pending`, length; length 0: stop).
// Chunks shrink from 8 to 1 point per thread as the work runs out (guided), so a slow point
// delays at most its own chunk.
#pragma once

#ifdef SLVS_HAVE_MPI
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <slvs/parallel/point_runner.hpp>

namespace slvs::inline parallel {

// A rank other than 0: computes the chunks it is given until told to stop; `computed` counts
// its points.
void mpi_worker(const std::vector<std::size_t>& pending, int threads, const PointFunction& compute,
                std::size_t& computed);

// Rank 0: dispatches `pending` to the other `size` - 1 ranks and computes its own chunks;
// store(row) takes one finished row (may throw); flush() is called after each batch. Returns the
// first error ("" if none).
std::string mpi_root(const std::vector<std::size_t>& pending, int threads, int size,
                     const PointFunction& compute,
                     const std::function<void(std::string_view)>& store,
                     const std::function<void()>& flush);

}  // namespace slvs::inline parallel
#endif
