// The one thread pool: independent work items handed out in index order to a
// fixed number of workers. Results go to per-item slots, so they do not
// depend on the thread count or the scheduling.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace tra {

/// Number of threads to use for `requested` (0 = all hardware threads).
inline int ResolveThreads(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

/// Calls fn(item, worker) for item = 0..n-1 on `threads` workers (0 = all
/// hardware threads); worker is in [0, threads), so per-worker state (one
/// Simulator each) can be indexed by it.
///
/// `stop`, if given, is asked before each item is handed out; once it says
/// true no further item is handed out. Every item handed out is finished, and
/// items are handed out in order, so the items done are exactly 0..k-1 for the
/// k returned (k = n unless stopped).
///
/// The first exception thrown by fn stops the hand-out and is rethrown here
/// once every worker has finished its current item.
template <class Fn>
long ParallelFor(long n, int threads, Fn&& fn, const std::function<bool()>& stop = {}) {
  threads = ResolveThreads(threads);
  std::atomic<long> next{0};
  std::atomic<bool> halted{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&](int worker) {
    while (!halted.load()) {
      if (stop && stop()) {
        halted.store(true);
        break;
      }
      const long i = next.fetch_add(1);
      if (i >= n) break;
      try {
        fn(i, worker);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        halted.store(true);
      }
    }
  };
  const int used = static_cast<int>(std::max<long>(1, std::min<long>(threads, n)));
  std::vector<std::thread> pool;
  for (int w = 1; w < used; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return std::min(next.load(), n);
}

}  // namespace tra
