// Shared machinery of the point analyses (analysis/sweep.hpp, analysis/basin.hpp): parameter
// ranges and the points they span, and a runner that computes independent points with OpenMP
// threads and MPI processes, journals them for resumption and reports progress.
//
// Contract of the runner (run_points):
// - A point is a pure function of its index: compute(i) returns the CSV cells of point i after
//   the index (no newline; tabs and newlines are replaced by spaces). The runner prepends
//   "i," so every row starts with its index.
// - The result holds one row per index, in index order, whatever the number of threads,
//   processes or resumptions: the rows, hence a CSV made of them, are identical byte for byte.
// - Threads: OpenMP, dynamic schedule (chunks of one point); options.threads = 0 takes the
//   OpenMP default (OMP_NUM_THREADS or the number of cores).
// - Processes: under mpirun with MPI compiled in, rank 0 hands out chunks of the pending
//   indices on request (guided: from 8 points per thread down to 1 as the work runs out), so a
//   slow point delays only its own chunk; its main thread only dispatches and collects (the only
//   thread calling MPI) while a second thread computes rank 0's own chunks. Rank 0 journals the
//   rows as they arrive and alone holds them at the end (other ranks get root = false and no
//   rows).
// - Journal (options.journal_dir set): the directory is locked (flock) for the run and holds
//   manifest.txt (the options.manifest key=value lines identifying the run) and journal.csv, to
//   which each completed point is appended as "<row>\t<checksum>\n" (FNV-1a 64, 16 hex digits)
//   in one write(2): per point with one process, per received chunk with several. On reload,
//   a line without its final newline or with a wrong checksum is dropped.
//   Without options.resume an existing journal directory is an error (it holds an interrupted
//   run); with it, a manifest that differs from options.manifest is an error naming the first
//   differing key, and the journal's points are not computed again. The caller removes the
//   directory (remove_journal) once the outputs are safely written.
//   Ownership: an existing directory is used only when it is a journal slvs made (manifest.txt
//   with its first line) or empty; anything else (a user's directory, a file, a symbolic link)
//   is an AnalysisError before any point is computed, and is left untouched. A new journal is
//   made complete (manifest, empty journal.csv, lock held) in a fresh sibling, then renamed
//   into place.
// - Fault injection, for tests only (root rank, journaled runs): with
//   SLVS_FAULT_KILL_AFTER_POINTS=K in the environment, the process sends itself SIGKILL as soon
//   as this run has journaled K points (exactly K with one process; whole chunks under MPI), a
//   crash at a known point. With SLVS_FAULT_PAUSE_AFTER_POINTS=K and SLVS_FAULT_PAUSE_FDS=W,R
//   it writes one byte to file descriptor W after K points, then blocks, journal locked, until
//   it reads a byte or end of file from R. A malformed value is an AnalysisError.
// - Progress (options.progress): lines on stderr from rank 0, at most one per
//   options.progress_interval seconds, "<label>: 120/400 points (30.0%), 41.2 points/s,
//   about 6.8 s left", and a final "<label>: 400 points in 9.71 s (...)".
// - Errors: AnalysisError for bad input and journal problems, OutputError for file failures;
//   an exception thrown by compute stops the run and is rethrown (on every rank).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace slvs {

// Bad input to an analysis (a malformed range, an unknown key...): one-line message.
class AnalysisError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// ---------------------------------------------------------------------------------------------
// Processes.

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

// ---------------------------------------------------------------------------------------------
// Parameter ranges.

// One --param / --grid value: "KEY=LO:HI:N" (a grid of N values from LO to HI inclusive) or
// "KEY=LO:HI" (a box for Monte Carlo sampling, count = 0).
struct ParamRange {
  std::string key;
  double lo = 0.0;
  double hi = 0.0;
  int count = 0;  // 0: no count given
};

// Parses "KEY=LO:HI:N" or "KEY=LO:HI". LO, HI finite numbers with LO <= HI, N an integer >= 1.
// count_required: "KEY=LO:HI" is an error. Throws AnalysisError "<option> <text>: <why>".
ParamRange parse_param_range(std::string_view text, std::string_view option, bool count_required);

// Grid value k of r (0 <= k < count): LO for k = 0, HI for k = count - 1 (count > 1), else
// LO + (HI - LO) k / (count - 1). count = 1 gives LO.
double grid_value(const ParamRange& r, int k);

// Indices along each axis of point `index` of the Cartesian product of axes of the given sizes,
// the last axis varying fastest (row-major).
std::vector<int> grid_indices(std::span<const int> counts, std::size_t index);

// Number of points of the Cartesian product (throws AnalysisError above 2^40).
std::size_t grid_size(std::span<const int> counts);

// Point `index` of a Monte Carlo run: value j = lo_j + (hi_j - lo_j) u, u uniform on [0, 1),
// drawn from std::mt19937_64 seeded with a hash of (seed, index): the same whatever the order,
// thread or process that draws it.
std::vector<double> monte_carlo_values(std::span<const ParamRange> boxes, std::uint64_t seed,
                                       std::size_t index);

// ---------------------------------------------------------------------------------------------
// CSV.

// A text cell: as is, or double-quoted (quotes doubled) when it holds a comma, a quote or a
// line break (line breaks and tabs become spaces).
std::string csv_text(std::string_view text);
// A whole CSV file: the header (csv_text of each column) and the rows, one line each.
std::string csv_document(const std::vector<std::string>& columns,
                         const std::vector<std::string>& rows);
// Splits one CSV row into cells (quoted cells unquoted).
std::vector<std::string> csv_split(std::string_view row);

// Counts of each value of the named columns over rows: result[name][value] = count. `columns`
// names the cells of each row in order (index included); unknown names are skipped.
std::map<std::string, std::map<std::string, std::size_t>> tally_columns(
    const std::vector<std::string>& rows, const std::vector<std::string>& columns,
    const std::vector<std::string>& names);

// ---------------------------------------------------------------------------------------------
// Running points.

struct PointRunOptions {
  int threads = 0;                    // 0: OpenMP default
  std::filesystem::path journal_dir;  // empty: no journal
  bool resume = false;
  std::vector<std::pair<std::string, std::string>> manifest;  // identifies the run (journal)
  bool progress = true;
  std::string label = "points";
  double progress_interval = 1.0;  // s
};

struct PointRunResult {
  bool root = true;               // false on MPI ranks other than 0: no rows
  std::vector<std::string> rows;  // "<index>,<cells>", in index order (root only)
  std::size_t resumed = 0;        // rows taken from the journal
  std::size_t computed = 0;       // rows computed by this run (root: by every rank)
  double seconds = 0.0;           // wall time of run_points
  int threads = 1;                // per process
  int processes = 1;
};

using PointFunction = std::function<std::string(std::size_t index)>;

// Computes points 0..count-1 (see the header comment). compute must be thread-safe.
PointRunResult run_points(std::size_t count, const PointFunction& compute,
                          const PointRunOptions& options);

// The journal directory of an output directory: DIR.partial beside DIR (absolute, normalised).
std::filesystem::path journal_directory_for(const std::filesystem::path& out);

// Removes a journal directory slvs made: its own files (manifest.txt, journal.csv, lock, their
// temporary files), then the directory if that left it empty. Anything else stays; a directory
// that is not a journal is not touched. No error when absent.
void remove_journal(const std::filesystem::path& journal_dir);

}  // namespace slvs
