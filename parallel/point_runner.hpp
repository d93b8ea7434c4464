// The runner of the point analyses (analysis/sweep.hpp, analysis/basin.hpp): computes independent
// points with OpenMP threads and MPI processes (process_group.hpp), journals them for resumption
// (journal.hpp) and reports progress. Their ranges: param_range.hpp; their rows: io/csv.hpp.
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

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <slvs/io/csv.hpp>
#include <slvs/parallel/analysis_error.hpp>
#include <slvs/parallel/journal.hpp>
#include <slvs/parallel/param_range.hpp>
#include <slvs/parallel/process_group.hpp>

namespace slvs::inline parallel {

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

}  // namespace slvs::inline parallel
