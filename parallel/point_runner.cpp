#include <slvs/parallel/point_runner.hpp>

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include <slvs/parallel/compute_points.hpp>
#include <slvs/parallel/mpi_distribution.hpp>
#include <slvs/parallel/mpi_transport.hpp>

#ifdef _OPENMP
#include <omp.h>
#endif
#ifdef SLVS_HAVE_MPI
#include <mpi.h>
#endif

namespace slvs::inline parallel {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ----------------------------------------------------------------------------- progress

std::string duration_text(double s) {
  char buffer[64];
  if (!std::isfinite(s)) return "?";
  if (s < 90)
    std::snprintf(buffer, sizeof buffer, "%.1f s", s);
  else if (s < 5400)
    std::snprintf(buffer, sizeof buffer, "%d min %02d s", int(s / 60), int(std::fmod(s, 60.0)));
  else
    std::snprintf(buffer, sizeof buffer, "%d h %02d min", int(s / 3600),
                  int(std::fmod(s, 3600.0) / 60));
  return buffer;
}

class Progress {
 public:
  Progress(const PointRunOptions& o, std::size_t total, std::size_t already, bool enabled)
      : enabled_(enabled && o.progress),
        label_(o.label),
        interval_(o.progress_interval),
        total_(total),
        already_(already),
        start_(Clock::now()),
        last_(start_) {}

  // `done` points in all (journal included).
  void update(std::size_t done) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_).count() < interval_ || done >= total_) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = double(done - std::min(done, already_)) / std::max(elapsed, 1e-9);
    std::fprintf(stderr, "%s: %zu/%zu points (%.1f%%), %.3g points/s, about %s left\n",
                 label_.c_str(), done, total_, 100.0 * double(done) / double(total_), rate,
                 rate > 0 ? duration_text(double(total_ - done) / rate).c_str() : "?");
    std::fflush(stderr);
  }

  void finish(std::size_t computed, int threads, int processes) {
    if (!enabled_) return;
    const double elapsed = seconds_since(start_);
    std::fprintf(stderr, "%s: %zu points in %s (%.3g points/s; %d thread%s x %d process%s",
                 label_.c_str(), total_, duration_text(elapsed).c_str(),
                 double(computed) / std::max(elapsed, 1e-9), threads, threads == 1 ? "" : "s",
                 processes, processes == 1 ? "" : "es");
    if (already_ > 0) std::fprintf(stderr, "; %zu from the journal", already_);
    std::fprintf(stderr, ")\n");
    std::fflush(stderr);
  }

 private:
  bool enabled_;
  std::string label_;
  double interval_;
  std::size_t total_, already_;
  Clock::time_point start_, last_;
};

// ----------------------------------------------------------------------------- fault injection

// Testing only (point_runner.hpp, docs/analysis.md section 5): a crash or a pause at a known
// point of a journaled run, read from the environment of the root rank.
class FaultInjection {
 public:
  static FaultInjection from_environment() {
    FaultInjection f;
    f.kill_after_ = positive("SLVS_FAULT_KILL_AFTER_POINTS");
    f.pause_after_ = positive("SLVS_FAULT_PAUSE_AFTER_POINTS");
    if (f.pause_after_ > 0) {
      const char* name = "SLVS_FAULT_PAUSE_FDS";
      const char* v = std::getenv(name);
      const std::string text = v != nullptr ? v : "";
      const auto comma = text.find(',');
      if (comma == std::string::npos || !descriptor(text.substr(0, comma), f.ready_fd_) ||
          !descriptor(text.substr(comma + 1), f.resume_fd_))
        throw AnalysisError(std::string(name) + ": expected two open file descriptors W,R, got '" +
                            text + "'");
    }
    return f;
  }

  // Called with the number of points this run has journaled so far (under the journal's lock).
  void journaled(std::size_t points) {
    if (pause_after_ > 0 && !paused_ && points >= pause_after_) {
      paused_ = true;
      const char byte = 'p';
      while (::write(ready_fd_, &byte, 1) < 0 && errno == EINTR) {
      }
      char answer = 0;
      while (::read(resume_fd_, &answer, 1) < 0 && errno == EINTR) {
      }
    }
    if (kill_after_ > 0 && points >= kill_after_) ::kill(::getpid(), SIGKILL);
  }

 private:
  static std::size_t positive(const char* name) {
    const char* v = std::getenv(name);
    if (v == nullptr || *v == '\0') return 0;
    const std::string_view text(v);
    std::size_t n = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
    if (ec != std::errc() || end != text.data() + text.size() || n == 0)
      throw AnalysisError(std::string(name) + ": expected a positive integer, got '" +
                          std::string(text) + "'");
    return n;
  }
  static bool descriptor(const std::string& text, int& fd) {
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), fd);
    return ec == std::errc() && end == text.data() + text.size() && fd >= 0 &&
           ::fcntl(fd, F_GETFD) != -1;
  }

  std::size_t kill_after_ = 0, pause_after_ = 0;
  int ready_fd_ = -1, resume_fd_ = -1;
  bool paused_ = false;
};

}  // namespace

PointRunResult run_points(std::size_t count, const PointFunction& compute,
                          const PointRunOptions& options) {
  const auto t0 = Clock::now();
  const ProcessGroup& group = process_group();
  PointRunResult result;
  result.root = group.root();
  result.processes = group.size;
#ifdef _OPENMP
  result.threads = options.threads > 0 ? options.threads : omp_get_max_threads();
#else
  result.threads = 1;
#endif
  const int threads = result.threads;

  // Root: journal and the pending indices.
  std::vector<std::string> rows;
  std::vector<char> have;
  std::unique_ptr<Journal> journal;
  FaultInjection fault;
  std::vector<std::size_t> pending;
  std::string error;
  if (group.root()) {
    try {
      rows.resize(count);
      have.assign(count, 0);
      if (!options.journal_dir.empty()) fault = FaultInjection::from_environment();
      if (!options.journal_dir.empty())
        journal = std::make_unique<Journal>(options.journal_dir, options.resume, options.manifest,
                                            count, rows, have, result.resumed);
      for (std::size_t i = 0; i < count; ++i)
        if (!have[i]) pending.push_back(i);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
#ifdef SLVS_HAVE_MPI
  if (group.size > 1) {
    bcast_error(error);
    unsigned long long n = pending.size();
    MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
    std::vector<unsigned long long> buffer(pending.begin(), pending.end());
    buffer.resize(n);
    if (n > 0) MPI_Bcast(buffer.data(), int(n), MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
    pending.assign(buffer.begin(), buffer.end());
  }
#endif
  if (!error.empty()) throw AnalysisError(error);

  Progress progress(options, count, result.resumed, group.root());
  std::size_t done = result.resumed;

  if (group.size == 1) {
    compute_parallel(pending, threads, compute, [&](std::size_t j, std::string row) {
      if (journal) journal->append(journal_line(row));
      rows[pending[j]] = std::move(row);
      ++result.computed;
      if (journal) fault.journaled(result.computed);
      progress.update(++done);
    });
  } else {
#ifdef SLVS_HAVE_MPI
    std::string error;
    if (group.root()) {
      std::string lines;
      const auto store = [&](std::string_view row) {
        std::size_t index = 0;
        if (!row_index(row, index) || index >= count || have[index])
          throw AnalysisError("internal error: a malformed or repeated row from a rank");
        rows[index] = std::string(row);
        have[index] = 1;
        lines += journal_line(row);
        ++done;
      };
      const auto flush = [&] {
        if (journal && !lines.empty()) {
          journal->append(lines);
          fault.journaled(done - result.resumed);
        }
        lines.clear();
        progress.update(done);
      };
      error = mpi_root(pending, threads, group.size, compute, store, flush);
      result.computed = done - result.resumed;
    } else {
      mpi_worker(pending, threads, compute, result.computed);
    }
    bcast_error(error);
#endif
  }

  result.seconds = seconds_since(t0);
  progress.finish(result.computed, threads, group.size);
  if (group.root()) result.rows = std::move(rows);
  return result;
}

}  // namespace slvs::inline parallel
