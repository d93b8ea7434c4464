#include <slvs/analysis/point_runner.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <memory>
#include <mutex>
#include <random>
#include <thread>

#include <slvs/sim/output_files.hpp>

#ifdef _OPENMP
#include <omp.h>
#endif
#ifdef SLVS_HAVE_MPI
#include <mpi.h>
#endif

namespace slvs {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string errno_text() {
  return std::strerror(errno);
}

std::string quoted(const fs::path& p) {
  return "'" + p.string() + "'";
}

// ----------------------------------------------------------------------------- environment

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

// ----------------------------------------------------------------------------- numbers

bool parse_double(std::string_view text, double& value) {
  if (text.empty()) return false;
  // from_chars does not take a leading '+'.
  if (text.front() == '+') text.remove_prefix(1);
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && end == text.data() + text.size();
}

std::string trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return std::string(s);
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// ----------------------------------------------------------------------------- journal

std::uint64_t fnv1a64(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string checksum_hex(std::string_view text) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(fnv1a64(text)));
  return buffer;
}

std::string journal_line(std::string_view row) {
  std::string line(row);
  line += '\t';
  line += checksum_hex(row);
  line += '\n';
  return line;
}

// The index at the start of a row ("<index>,..."), or false.
bool row_index(std::string_view row, std::size_t& index) {
  const auto comma = row.find(',');
  if (comma == 0 || comma == std::string_view::npos) return false;
  const auto [end, ec] = std::from_chars(row.data(), row.data() + comma, index);
  return ec == std::errc() && end == row.data() + comma;
}

std::string escape_manifest(std::string_view v) {
  std::string out;
  for (const char c : v) {
    if (c == '\\')
      out += "\\\\";
    else if (c == '\n')
      out += "\\n";
    else
      out += c;
  }
  return out;
}

constexpr std::string_view kManifestHeader =
    "# slvs point-run manifest: the arguments of the interrupted run";

std::string manifest_text(const std::vector<std::pair<std::string, std::string>>& manifest) {
  std::string text(kManifestHeader);
  text += '\n';
  for (const auto& [key, value] : manifest) text += key + "=" + escape_manifest(value) + "\n";
  return text;
}

// True when dir/manifest.txt is a regular file starting with the manifest's first line: a
// journal directory slvs made.
bool is_journal_directory(const fs::path& dir) {
  std::error_code ec;
  const fs::path manifest = dir / "manifest.txt";
  if (!fs::is_regular_file(fs::symlink_status(manifest, ec))) return false;
  std::ifstream in(manifest, std::ios::binary);
  std::string line;
  return std::getline(in, line) && line == kManifestHeader;
}

void write_all(int fd, std::string_view text, const fs::path& path) {
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw OutputError("journal " + quoted(path) + ": cannot write (" + errno_text() + ")");
    written += std::size_t(n);
  }
}

// The journal directory of one run, held (flock) while the object lives. Root rank only.
// An existing directory is used only when it is a journal slvs made (is_journal_directory) or
// empty; a new one is made complete in a fresh sibling, locked, then renamed into place.
class Journal {
 public:
  Journal(const fs::path& dir, const PointRunOptions& options, std::size_t count,
          std::vector<std::string>& rows, std::vector<char>& have, std::size_t& loaded)
      : dir_(dir) {
    const std::string context = "journal directory " + quoted(dir_);
    std::error_code ec;
    const fs::file_status status = fs::symlink_status(dir_, ec);
    if (fs::is_symlink(status))
      throw AnalysisError(context +
                          " is a symbolic link; slvs uses only a journal directory it made: "
                          "move it away or choose another --out");
    if (fs::exists(status) && !fs::is_directory(status))
      throw AnalysisError(context + " exists and is not a directory");
    const bool existed = fs::is_directory(status) && !fs::is_empty(dir_, ec);
    if (existed) {
      if (!is_journal_directory(dir_))
        throw AnalysisError(context +
                            " exists and is not an slvs journal (no slvs manifest.txt); slvs "
                            "does not delete what it did not write: move it away or choose "
                            "another --out");
      lock(dir_);
      if (!options.resume)
        throw AnalysisError(context +
                            " holds an interrupted run: rerun with --resume (and the same "
                            "arguments) to continue it, or delete it");
      check_manifest(read_text_file(dir_ / "manifest.txt"), options.manifest);
      loaded = load(count, rows, have);
    } else {
      create(options);
    }
    fd_ = ::open(journal_path().c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw OutputError("journal " + quoted(journal_path()) + ": cannot open (" + errno_text() +
                        ")");
  }
  ~Journal() {
    if (fd_ >= 0) ::close(fd_);
    if (lock_fd_ >= 0) ::close(lock_fd_);
  }
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  void append(std::string_view lines) {
    if (!lines.empty()) write_all(fd_, lines, journal_path());
  }

 private:
  fs::path journal_path() const { return dir_ / "journal.csv"; }

  // Locks dir/lock (created if missing). The lock follows the file when dir is renamed.
  void lock(const fs::path& dir) {
    const fs::path path = dir / "lock";
    lock_fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock_fd_ < 0)
      throw OutputError("journal lock " + quoted(path) + ": cannot open (" + errno_text() + ")");
    if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
      if (errno == EWOULDBLOCK)
        throw AnalysisError("journal directory " + quoted(dir_) +
                            " is in use by another running process");
      throw OutputError("journal lock " + quoted(path) + ": " + errno_text());
    }
  }

  // A new journal: manifest, empty journal and held lock in a fresh sibling, renamed onto dir_
  // (absent or empty), so that dir_ never holds a partial journal.
  void create(const PointRunOptions& options) {
    const std::string context = "journal directory " + quoted(dir_);
    std::error_code ec;
    fs::create_directories(dir_.parent_path(), ec);
    if (ec) throw OutputError(context + ": cannot create its parent (" + ec.message() + ")");
    const fs::path staging = create_temporary_directory(dir_);
    try {
      write_file_atomic(staging / "manifest.txt", manifest_text(options.manifest));
      write_file_atomic(staging / "journal.csv", "");
      lock(staging);
      fs::rename(staging, dir_, ec);  // replaces at most an empty directory
      if (ec)
        throw AnalysisError(
            context + " appeared while this run was starting (another run?): " + ec.message());
    } catch (...) {
      if (lock_fd_ >= 0) ::close(lock_fd_);
      lock_fd_ = -1;
      fs::remove_all(staging, ec);  // made above
      throw;
    }
  }

  void check_manifest(const std::string& text,
                      const std::vector<std::pair<std::string, std::string>>& expected) {
    std::vector<std::pair<std::string, std::string>> found;
    std::size_t start = 0;
    while (start < text.size()) {
      std::size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      const std::string line = text.substr(start, end - start);
      start = end + 1;
      if (line.empty() || line[0] == '#') continue;
      const auto eq = line.find('=');
      if (eq == std::string::npos) continue;
      found.emplace_back(line.substr(0, eq), line.substr(eq + 1));
    }
    const std::string context = "--resume: the interrupted run in " + quoted(dir_);
    for (std::size_t i = 0; i < std::max(found.size(), expected.size()); ++i) {
      if (i >= found.size())
        throw AnalysisError(context + " has no '" + expected[i].first +
                            "' (not the same command?)");
      if (i >= expected.size() || found[i].first != expected[i].first)
        throw AnalysisError(context + " was started by a different command ('" + found[i].first +
                            "' where '" + (i < expected.size() ? expected[i].first : "") +
                            "' was expected)");
      if (found[i].second != escape_manifest(expected[i].second))
        throw AnalysisError(context + " used a different " + expected[i].first +
                            "; give the same arguments, or delete " + quoted(dir_) +
                            " to start afresh");
    }
  }

  // Keeps the complete, intact lines of the journal and rewrites it with only those.
  std::size_t load(std::size_t count, std::vector<std::string>& rows, std::vector<char>& have) {
    std::string text;
    std::error_code ec;
    if (fs::exists(journal_path(), ec)) text = read_text_file(journal_path());
    std::string kept;
    std::size_t loaded = 0;
    std::size_t start = 0;
    while (start < text.size()) {
      const std::size_t end = text.find('\n', start);
      if (end == std::string::npos) break;  // no final newline: an interrupted write
      const std::string_view line(text.data() + start, end - start);
      start = end + 1;
      const auto tab = line.rfind('\t');
      if (tab == std::string_view::npos) continue;
      const std::string_view row = line.substr(0, tab);
      if (line.substr(tab + 1) != checksum_hex(row)) continue;
      std::size_t index = 0;
      if (!row_index(row, index) || index >= count || have[index]) continue;
      rows[index] = std::string(row);
      have[index] = 1;
      kept += journal_line(row);
      ++loaded;
    }
    if (kept.size() != text.size()) write_file_atomic(journal_path(), kept);
    return loaded;
  }

  fs::path dir_;
  int fd_ = -1;
  int lock_fd_ = -1;
};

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

// ----------------------------------------------------------------------------- computing

std::string sanitised(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  return text;
}

// Computes the points `indices` with OpenMP; on_done(j, row) is called for indices[j] under a
// lock. The first exception (from compute or on_done) is rethrown after the loop.
template <class OnDone>
void compute_parallel(const std::vector<std::size_t>& indices, int threads,
                      const PointFunction& compute, OnDone&& on_done) {
  std::exception_ptr failure;
  std::atomic<bool> failed{false};
  std::mutex mutex;
  const long n = long(indices.size());
  auto fail = [&](std::exception_ptr e) {
    std::lock_guard<std::mutex> guard(mutex);
    if (!failure) failure = e;
    failed = true;
  };
#ifndef _OPENMP
  (void)threads;  // built without OpenMP: one thread
#endif
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (long j = 0; j < n; ++j) {
    if (failed.load(std::memory_order_relaxed)) continue;
    std::string row;
    try {
      row = std::to_string(indices[std::size_t(j)]) + "," +
            sanitised(compute(indices[std::size_t(j)]));
    } catch (...) {
      fail(std::current_exception());
      continue;
    }
    std::lock_guard<std::mutex> guard(mutex);
    if (failed.load(std::memory_order_relaxed)) continue;
    try {
      on_done(std::size_t(j), std::move(row));
    } catch (...) {
      if (!failure) failure = std::current_exception();
      failed = true;
    }
  }
  if (failure) std::rethrow_exception(failure);
}

#ifdef SLVS_HAVE_MPI
void bcast_string(std::string& s, int root) {
  unsigned long long n = s.size();
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, root, MPI_COMM_WORLD);
  s.resize(n);
  if (n > 0) MPI_Bcast(s.data(), int(n), MPI_CHAR, root, MPI_COMM_WORLD);
}

// Every rank: throws when `error` (meaningful on the root) is not empty.
void bcast_error(std::string error) {
  bcast_string(error, 0);
  if (!error.empty()) throw AnalysisError(error);
}

// Dynamic distribution over MPI ranks. The root's main thread only dispatches (it alone calls
// MPI: MPI_THREAD_FUNNELED) while a second thread computes the root's own chunks with OpenMP.
// A worker sends a request carrying the rows of its previous chunk ("0" + rows, or "1" + an
// error message) and receives the next chunk (start position in `pending`, length; length 0:
// stop). Chunks shrink from 8 to 1 point per thread as the work runs out (guided), so a slow
// point delays at most its own chunk.
constexpr int kTagRequest = 7301;
constexpr int kTagAssign = 7302;

std::size_t chunk_length(std::size_t remaining, int size, int threads) {
  const std::size_t t = std::size_t(std::max(threads, 1));
  return std::min(remaining,
                  std::clamp<std::size_t>(remaining / (4 * std::size_t(size)), t, 8 * t));
}

void mpi_worker(const std::vector<std::size_t>& pending, int threads, const PointFunction& compute,
                std::size_t& computed) {
  std::string payload = "0";
  for (;;) {
    MPI_Send(payload.data(), int(payload.size()), MPI_CHAR, 0, kTagRequest, MPI_COMM_WORLD);
    unsigned long long assign[2] = {0, 0};
    MPI_Recv(assign, 2, MPI_UNSIGNED_LONG_LONG, 0, kTagAssign, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (assign[1] == 0) break;
    const std::vector<std::size_t> mine(pending.begin() + std::ptrdiff_t(assign[0]),
                                        pending.begin() + std::ptrdiff_t(assign[0] + assign[1]));
    std::vector<std::string> local(mine.size());
    try {
      compute_parallel(mine, threads, compute,
                       [&](std::size_t j, std::string row) { local[j] = std::move(row); });
      payload = "0";
      for (const std::string& row : local) {
        payload += row;
        payload += '\n';
      }
      computed += mine.size();
    } catch (const std::exception& e) {
      payload = std::string("1") + e.what();
    }
  }
}

// Returns the first error ("" if none). store(row) takes one finished row (may throw);
// flush() is called after each batch.
template <class Store, class Flush>
std::string mpi_root(const std::vector<std::size_t>& pending, int threads, int size,
                     const PointFunction& compute, Store&& store, Flush&& flush) {
  std::mutex mutex;  // next, error
  std::size_t next = 0;
  std::string error;
  const auto take = [&](unsigned long long& start, unsigned long long& length) {
    std::lock_guard<std::mutex> guard(mutex);
    start = next;
    length = error.empty() ? chunk_length(pending.size() - next, size, threads) : 0;
    next += length;
  };
  const auto fail = [&](const std::string& what) {
    std::lock_guard<std::mutex> guard(mutex);
    if (error.empty()) error = what.empty() ? std::string("a rank failed") : what;
  };

  std::mutex queue_mutex;  // finished_rows, local_done
  std::vector<std::string> finished_rows;
  bool local_done = false;
  std::thread local([&] {
    for (;;) {
      unsigned long long start = 0, length = 0;
      take(start, length);
      if (length == 0) break;
      const std::vector<std::size_t> mine(pending.begin() + std::ptrdiff_t(start),
                                          pending.begin() + std::ptrdiff_t(start + length));
      try {
        compute_parallel(mine, threads, compute, [&](std::size_t, std::string row) {
          std::lock_guard<std::mutex> guard(queue_mutex);
          finished_rows.push_back(std::move(row));
        });
      } catch (const std::exception& e) {
        fail(e.what());
        break;
      } catch (...) {
        fail("unknown error");
        break;
      }
    }
    std::lock_guard<std::mutex> guard(queue_mutex);
    local_done = true;
  });

  int active = size - 1;
  for (;;) {
    bool busy = false;
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, kTagRequest, MPI_COMM_WORLD, &flag, &status);
    if (flag) {
      busy = true;
      int n = 0;
      MPI_Get_count(&status, MPI_CHAR, &n);
      std::string payload(std::size_t(n), '\0');
      MPI_Recv(payload.data(), n, MPI_CHAR, status.MPI_SOURCE, kTagRequest, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
      if (payload.empty() || payload[0] != '0') {
        fail(payload.empty() ? std::string() : payload.substr(1));
      } else {
        try {
          for (std::size_t at = 1; at < payload.size();) {
            const std::size_t end = payload.find('\n', at);
            store(std::string_view(payload).substr(at, end - at));
            at = end + 1;
          }
        } catch (const std::exception& e) {
          fail(e.what());
        }
      }
      unsigned long long assign[2] = {0, 0};
      take(assign[0], assign[1]);
      MPI_Send(assign, 2, MPI_UNSIGNED_LONG_LONG, status.MPI_SOURCE, kTagAssign, MPI_COMM_WORLD);
      if (assign[1] == 0) --active;
    }
    std::vector<std::string> got;
    bool finished = false;
    {
      std::lock_guard<std::mutex> guard(queue_mutex);
      got.swap(finished_rows);
      finished = local_done;
    }
    try {
      for (const std::string& row : got) store(row);
      flush();
    } catch (const std::exception& e) {
      fail(e.what());
    }
    if (!got.empty()) busy = true;
    if (active == 0 && finished) break;
    if (!busy) std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  local.join();
  std::lock_guard<std::mutex> guard(mutex);
  return error;
}
#endif

}  // namespace

// ----------------------------------------------------------------------------- processes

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

// ----------------------------------------------------------------------------- ranges

ParamRange parse_param_range(std::string_view text, std::string_view option, bool count_required) {
  const std::string context = std::string(option) + " '" + std::string(text) + "'";
  const auto eq = text.find('=');
  if (eq == std::string_view::npos)
    throw AnalysisError(context + ": expected KEY=LO:HI" + (count_required ? ":N" : "[:N]"));
  ParamRange r;
  r.key = trimmed(text.substr(0, eq));
  if (r.key.empty()) throw AnalysisError(context + ": empty key");
  const std::string_view spec = text.substr(eq + 1);
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const auto colon = spec.find(':', start);
    parts.push_back(trimmed(spec.substr(
        start, colon == std::string_view::npos ? std::string_view::npos : colon - start)));
    if (colon == std::string_view::npos) break;
    start = colon + 1;
  }
  if (parts.size() != 3 && parts.size() != 2)
    throw AnalysisError(context + ": expected KEY=LO:HI" + (count_required ? ":N" : "[:N]"));
  if (parts.size() == 2 && count_required)
    throw AnalysisError(context + ": missing the number of values (KEY=LO:HI:N; or use --samples)");
  if (!parse_double(parts[0], r.lo) || !std::isfinite(r.lo))
    throw AnalysisError(context + ": LO is not a finite number: '" + parts[0] + "'");
  if (!parse_double(parts[1], r.hi) || !std::isfinite(r.hi))
    throw AnalysisError(context + ": HI is not a finite number: '" + parts[1] + "'");
  if (r.lo > r.hi) throw AnalysisError(context + ": LO > HI");
  if (parts.size() == 3) {
    long n = 0;
    const auto [end, ec] = std::from_chars(parts[2].data(), parts[2].data() + parts[2].size(), n);
    if (ec != std::errc() || end != parts[2].data() + parts[2].size())
      throw AnalysisError(context + ": N is not an integer: '" + parts[2] + "'");
    if (n < 1) throw AnalysisError(context + ": N must be >= 1, got " + parts[2]);
    if (n > 100000000) throw AnalysisError(context + ": N is too large");
    r.count = int(n);
  }
  return r;
}

double grid_value(const ParamRange& r, int k) {
  if (k <= 0 || r.count <= 1) return r.lo;
  if (k >= r.count - 1) return r.hi;
  return r.lo + (r.hi - r.lo) * (double(k) / double(r.count - 1));
}

std::size_t grid_size(std::span<const int> counts) {
  std::size_t n = 1;
  for (const int c : counts) {
    if (c < 1) throw AnalysisError("grid: an axis has no value");
    n *= std::size_t(c);
    if (n > (std::size_t(1) << 40)) throw AnalysisError("grid: too many points");
  }
  return n;
}

std::vector<int> grid_indices(std::span<const int> counts, std::size_t index) {
  std::vector<int> k(counts.size());
  for (std::size_t a = counts.size(); a-- > 0;) {
    k[a] = int(index % std::size_t(counts[a]));
    index /= std::size_t(counts[a]);
  }
  return k;
}

std::vector<double> monte_carlo_values(std::span<const ParamRange> boxes, std::uint64_t seed,
                                       std::size_t index) {
  std::mt19937_64 rng(splitmix64(splitmix64(seed) ^ splitmix64(0x5eed0000ULL + index)));
  std::vector<double> v;
  v.reserve(boxes.size());
  for (const ParamRange& b : boxes) {
    // 53 random bits -> [0, 1), independent of the standard library's distributions.
    const double u = double(rng() >> 11) * 0x1.0p-53;
    v.push_back(b.lo == b.hi ? b.lo : b.lo + (b.hi - b.lo) * u);
  }
  return v;
}

// ----------------------------------------------------------------------------- CSV

std::string csv_text(std::string_view text) {
  std::string cell = sanitised(std::string(text));
  if (cell.find_first_of(",\"") == std::string::npos) return cell;
  std::string out = "\"";
  for (const char c : cell) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string csv_document(const std::vector<std::string>& columns,
                         const std::vector<std::string>& rows) {
  std::string text;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i > 0) text += ',';
    text += csv_text(columns[i]);
  }
  text += '\n';
  for (const std::string& row : rows) text += row + '\n';
  return text;
}

std::vector<std::string> csv_split(std::string_view row) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted_cell = false;
  for (std::size_t i = 0; i < row.size(); ++i) {
    const char c = row[i];
    if (quoted_cell) {
      if (c == '"' && i + 1 < row.size() && row[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted_cell = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted_cell = true;
    } else if (c == ',') {
      cells.push_back(std::move(cell));
      cell.clear();
    } else {
      cell += c;
    }
  }
  cells.push_back(std::move(cell));
  return cells;
}

std::map<std::string, std::map<std::string, std::size_t>> tally_columns(
    const std::vector<std::string>& rows, const std::vector<std::string>& columns,
    const std::vector<std::string>& names) {
  std::map<std::string, std::map<std::string, std::size_t>> counts;
  std::vector<std::pair<std::string, std::size_t>> wanted;
  for (const std::string& name : names) {
    const auto it = std::find(columns.begin(), columns.end(), name);
    if (it == columns.end()) continue;
    wanted.emplace_back(name, std::size_t(it - columns.begin()));
    counts[name];
  }
  for (const std::string& row : rows) {
    const std::vector<std::string> cells = csv_split(row);
    for (const auto& [name, column] : wanted)
      if (column < cells.size()) ++counts[name][cells[column]];
  }
  return counts;
}

// ----------------------------------------------------------------------------- runner

fs::path journal_directory_for(const fs::path& out) {
  fs::path p = fs::absolute(out).lexically_normal();
  if (!p.has_filename() && p.has_relative_path()) p = p.parent_path();
  p += ".partial";
  return p;
}

void remove_journal(const fs::path& journal_dir) {
  if (!is_journal_directory(journal_dir)) return;  // not a journal slvs made
  std::error_code ec;
  const std::vector<std::string> names{"journal.csv", "lock"};
  for (const std::string& name : names) fs::remove(journal_dir / name, ec);
  // Temporary files of an interrupted write_file_atomic: <name>.tmp-<pid>-<n>.
  std::vector<fs::path> leftovers;
  for (fs::directory_iterator it(journal_dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    for (const char* prefix : {"journal.csv.tmp-", "manifest.txt.tmp-"})
      if (name.rfind(prefix, 0) == 0 && it->is_regular_file()) leftovers.push_back(it->path());
  }
  for (const fs::path& p : leftovers) fs::remove(p, ec);
  fs::remove(journal_dir / "manifest.txt", ec);
  fs::remove(journal_dir, ec);  // only once empty: anything else stays
}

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
        journal = std::make_unique<Journal>(options.journal_dir, options, count, rows, have,
                                            result.resumed);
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

}  // namespace slvs
