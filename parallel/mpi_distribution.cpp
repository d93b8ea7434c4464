// The MPI distribution of a point run (mpi_distribution.hpp).
#ifdef SLVS_HAVE_MPI
#include <slvs/parallel/mpi_distribution.hpp>

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <mutex>
#include <thread>

#include <slvs/parallel/compute_points.hpp>

namespace slvs::inline parallel {
namespace {

constexpr int kTagRequest = 7301;
constexpr int kTagAssign = 7302;

std::size_t chunk_length(std::size_t remaining, int size, int threads) {
  const std::size_t t = std::size_t(std::max(threads, 1));
  return std::min(remaining,
                  std::clamp<std::size_t>(remaining / (4 * std::size_t(size)), t, 8 * t));
}

}  // namespace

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

std::string mpi_root(const std::vector<std::size_t>& pending, int threads, int size,
                     const PointFunction& compute,
                     const std::function<void(std::string_view)>& store,
                     const std::function<void()>& flush) {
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

}  // namespace slvs::inline parallel
#endif
