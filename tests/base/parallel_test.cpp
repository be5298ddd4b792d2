// The one thread pool (src/base/parallel.hpp): every item once, on a worker
// in range; a stop leaves a finished prefix; the first exception comes back.
#include "base/parallel.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace tra {
namespace {

TEST(ParallelFor, EveryItemRunsOnceOnAWorkerInRange) {
  for (int threads : {1, 2, 3, 8}) {
    std::vector<std::atomic<int>> count(1000);
    std::atomic<bool> bad_worker{false};
    const long done = ParallelFor(1000, threads, [&](long i, int worker) {
      count[static_cast<size_t>(i)].fetch_add(1);
      if (worker < 0 || worker >= threads) bad_worker.store(true);
    });
    EXPECT_EQ(done, 1000);
    EXPECT_FALSE(bad_worker.load());
    for (const auto& c : count) ASSERT_EQ(c.load(), 1) << threads << " threads";
  }
}

TEST(ParallelFor, NoItemsIsFine) {
  EXPECT_EQ(ParallelFor(0, 4, [](long, int) { ADD_FAILURE(); }), 0);
}

TEST(ParallelFor, AStopLeavesExactlyTheFinishedPrefix) {
  for (int threads : {1, 2, 4}) {
    std::vector<std::atomic<int>> count(500);
    std::atomic<long> started{0};
    const long done = ParallelFor(
        500, threads,
        [&](long i, int) {
          started.fetch_add(1);
          count[static_cast<size_t>(i)].fetch_add(1);
        },
        [&] { return started.load() >= 100; });
    EXPECT_GE(done, 100);
    EXPECT_LT(done, 100 + threads + 1);
    for (long i = 0; i < 500; ++i) ASSERT_EQ(count[static_cast<size_t>(i)].load(), i < done ? 1 : 0) << i;
  }
}

TEST(ParallelFor, TheFirstExceptionIsRethrownAndStopsTheHandOut) {
  for (int threads : {1, 3}) {
    std::atomic<long> ran{0};
    EXPECT_THROW(ParallelFor(100000, threads,
                             [&](long i, int) {
                               ran.fetch_add(1);
                               if (i == 10) throw std::runtime_error("item 10");
                             }),
                 std::runtime_error);
    EXPECT_LT(ran.load(), 1000) << "the hand-out stops after a failure";
  }
}

TEST(ResolveThreads, ZeroMeansTheHardware) {
  EXPECT_EQ(ResolveThreads(3), 3);
  EXPECT_GE(ResolveThreads(0), 1);
}

}  // namespace
}  // namespace tra
