// Runs independent work items on a fixed number of threads. Items are
// handed out dynamically, so results must be written to per-item slots:
// then they do not depend on the thread count or the scheduling.
#pragma once

#include <atomic>
#include <exception>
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

/// Calls fn(item, worker) for item = 0..n-1 on `threads` workers; worker is in
/// [0, threads), so per-worker state (one Simulator each) can be indexed by it.
/// The first exception thrown by fn stops the hand-out and is rethrown here.
template <class Fn>
void ParallelFor(long n, int threads, Fn&& fn) {
  threads = ResolveThreads(threads);
  if (threads <= 1 || n <= 1) {
    for (long i = 0; i < n; ++i) fn(i, 0);
    return;
  }
  std::atomic<long> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&](int worker) {
    for (long i = next.fetch_add(1); i < n; i = next.fetch_add(1)) {
      try {
        fn(i, worker);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next.store(n);
      }
    }
  };
  std::vector<std::thread> pool;
  const int used = static_cast<int>(std::min<long>(threads, n));
  for (int w = 1; w < used; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace tra
