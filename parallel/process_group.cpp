#include <slvs/parallel/process_group.hpp>

#include <cstdlib>
#include <exception>
#include <string>

#include <slvs/parallel/analysis_error.hpp>
#include <slvs/parallel/mpi_transport.hpp>

#ifdef SLVS_HAVE_MPI
#include <mpi.h>
#endif

namespace slvs::inline parallel {
namespace {

#ifndef SLVS_HAVE_MPI
long env_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) {
    const char* v = std::getenv(name);
    if (v != nullptr && *v != '\0') return std::strtol(v, nullptr, 10);
  }
  return 1;
}
#endif

#ifdef SLVS_HAVE_MPI
void finalize_mpi() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}
#endif

}  // namespace

#ifdef SLVS_HAVE_MPI
void bcast_string(std::string& s, int root) {
  unsigned long long n = s.size();
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, root, MPI_COMM_WORLD);
  s.resize(n);
  if (n > 0) MPI_Bcast(s.data(), int(n), MPI_CHAR, root, MPI_COMM_WORLD);
}

void bcast_error(std::string error) {
  bcast_string(error, 0);
  if (!error.empty()) throw AnalysisError(error);
}
#endif

bool mpi_compiled() {
#ifdef SLVS_HAVE_MPI
  return true;
#else
  return false;
#endif
}

bool launched_by_mpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) {
    const char* v = std::getenv(name);
    if (v != nullptr && *v != '\0') return true;
  }
  return false;
}

const ProcessGroup& process_group() {
  static const ProcessGroup group = [] {
    ProcessGroup g;
    if (!launched_by_mpi()) return g;
#ifdef SLVS_HAVE_MPI
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (!initialised) {
      int provided = 0;
      MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
      std::atexit(finalize_mpi);
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &g.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &g.size);
    g.mpi = true;
#else
    const long n = env_size();
    if (n > 1)
      throw AnalysisError("started by an MPI launcher with " + std::to_string(n) +
                          " processes, but this slvs was built without MPI (install "
                          "libopenmpi-dev and rebuild); run it without mpirun");
#endif
    return g;
  }();
  return group;
}

void run_on_root(const std::function<void()>& action) {
  const ProcessGroup& group = process_group();
  if (group.size == 1) return action();
  std::exception_ptr failure;
  std::string error;
  if (group.root()) {
    try {
      action();
    } catch (const std::exception& e) {
      failure = std::current_exception();
      error = e.what();
    } catch (...) {
      failure = std::current_exception();
      error = "unknown error";
    }
  }
#ifdef SLVS_HAVE_MPI
  bcast_string(error, 0);
#endif
  if (failure) std::rethrow_exception(failure);
  if (!error.empty()) throw AnalysisError(error);
}

}  // namespace slvs::inline parallel
