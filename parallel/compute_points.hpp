// Computing a list of points with OpenMP threads (internal to parallel/: run_points and the MPI
// distribution).
#pragma once

#include <atomic>
#include <exception>
#include <mutex>
#include <string>
#include <vector>

#include <slvs/io/csv.hpp>
#include <slvs/parallel/point_runner.hpp>

namespace slvs::inline parallel {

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
            csv_single_line(compute(indices[std::size_t(j)]));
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

}  // namespace slvs::inline parallel
