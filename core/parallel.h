// core/parallel.h — the one thread helper of core/ (the phantom's volume, the
// validation study's cases): job(i) for every index on a few std::threads.
// Results are deterministic regardless of the thread count as long as job(i)
// depends on i alone and writes only its own outputs (no shared random
// streams, no accumulation across indices in completion order); the callers
// keep to that. No VTK (vtkSMPTools would do, but core/ does not link VTK).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace trusmesh {

/// The number of worker threads for a request: `requested` if > 0, else one
/// per core (at least 1).
inline int resolve_threads(int requested) {
  if (requested > 0) return requested;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

/// Runs job(i) for every i in [0, n) on min(threads, n) threads (the calling
/// thread is one of them; threads < 1 counts as 1). Indices are handed out in
/// increasing order, one at a time, to whichever thread is free. The first
/// exception a job lets through stops the handing out and is rethrown here
/// after every thread has finished its current job.
template <class Job>
void parallel_for(std::size_t n, int threads, const Job& job) {
  if (n == 0) return;
  const std::size_t t = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, threads)), n);
  if (t == 1) {
    for (std::size_t i = 0; i < n; ++i) job(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (;;) {
      const std::size_t i = next++;
      if (i >= n) return;
      try {
        job(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = n;
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(t - 1);
  for (std::size_t k = 1; k < t; ++k) pool.emplace_back(worker);
  worker();
  for (std::thread& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace trusmesh
