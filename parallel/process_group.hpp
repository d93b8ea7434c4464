// The processes of a run: one, or the ranks of an MPI launch (when MPI is compiled in).
#pragma once

#include <functional>

namespace slvs::inline parallel {

struct ProcessGroup {
  int rank = 0;
  int size = 1;
  bool mpi = false;  // MPI initialised by this process
  bool root() const { return rank == 0; }
};

// True when this build has MPI support (SLVS_HAVE_MPI).
bool mpi_compiled();

// True when the environment says this process was started by mpirun / an MPI launcher
// (OMPI_COMM_WORLD_SIZE or PMI_SIZE is set).
bool launched_by_mpi();

// The processes of this run. The first call initialises MPI (MPI_THREAD_FUNNELED; MPI_Finalize
// registered with atexit) when launched_by_mpi() and mpi_compiled(); otherwise {0, 1}: the
// tool never needs an MPI runtime otherwise. Throws AnalysisError when launched with several
// processes by an MPI launcher but built without MPI.
const ProcessGroup& process_group();

// Runs `action` on rank 0 only (a check of the outputs, say). When it throws, every rank throws:
// rank 0 the original exception, the others an AnalysisError with its message, so that no rank
// is left waiting for the others. Without several processes: action().
void run_on_root(const std::function<void()>& action);

}  // namespace slvs::inline parallel
