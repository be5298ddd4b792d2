// A metrics-only run (no observer) allocates nothing per step: the number
// of heap allocations of a run does not grow with t_end. Counted, not timed.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "sim/simulator.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace tra {
namespace {

long AllocationsOfRun(Simulator& sim, const Params& p, SimResult& result) {
  const long before = g_allocations.load();
  result = sim.Run(p);
  return g_allocations.load() - before;
}

TEST(SimulatorAllocation, MetricsOnlyRunAllocatesIndependentlyOfLength) {
  for (bool continuous : {false, true}) {
    Params p;
    if (continuous) {
      p.controller.sample_time = 0.0;
      p.sensor.noise_std_deg = 0.0;
    }
    Simulator sim;
    SimResult warm, short_run, long_run;
    p.sim.t_end = 2.0;
    AllocationsOfRun(sim, p, warm);  // creates the integrator once
    const long a = AllocationsOfRun(sim, p, short_run);
    p.sim.t_end = 8.0;  // 4x the steps; the same single stop event
    const long b = AllocationsOfRun(sim, p, long_run);
    ASSERT_TRUE(short_run.ok() && long_run.ok());
    ASSERT_EQ(short_run.events.size(), long_run.events.size());
    // Many more steps and four times the rows (continuous mode takes long
    // steps once the transient is over, so its steps grow less than 4x).
    EXPECT_GT(long_run.stats.steps, short_run.stats.steps + 300);
    EXPECT_EQ(long_run.rows - 1, 4 * (short_run.rows - 1));
    EXPECT_EQ(a, b) << (continuous ? "continuous" : "sampled") << " mode";
    EXPECT_LT(b, 50) << "set-up should be cheap";
  }
}

}  // namespace
}  // namespace tra
