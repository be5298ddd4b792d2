// Measuring: clocks, order statistics, heap counters (malloc and friends
// are interposed in heap_hook.cpp, so C allocations inside SUNDIALS count
// too), peak RSS, the load average, and running a child program without a
// shell.
#pragma once

#include <string>
#include <vector>

namespace tra::bench {

/// Monotonic wall clock [s].
double WallSeconds();
/// CPU time of the calling thread [s] (excludes time the thread was preempted).
double ThreadCpuSeconds();
/// Whose CPU time ProcessCpuSeconds reports (getrusage's RUSAGE_SELF or
/// RUSAGE_CHILDREN).
enum class CpuOf {
  kSelf,      ///< the whole process, all threads
  kChildren,  ///< its terminated and waited-for children
};
/// User + system time of `who` [s].
double ProcessCpuSeconds(CpuOf who = CpuOf::kSelf);

/// Order statistics of a sample.
struct Summary {
  int n = 0;
  double median = 0, min = 0, q1 = 0, q3 = 0, max = 0;
};
Summary Summarize(std::vector<double> values);

/// Heap counters of the whole process since it started.
struct HeapCounters {
  long calls = 0;        ///< malloc, calloc, realloc, aligned allocations
  long live_bytes = 0;   ///< usable bytes currently allocated
  long peak_bytes = 0;   ///< highest live_bytes since the last ResetHeapPeak
};
/// False when the counters are not available (sanitizer builds: the
/// sanitizer owns malloc).
bool HeapCountingAvailable();
HeapCounters ReadHeapCounters();
/// Sets peak_bytes to the current live_bytes.
void ResetHeapPeak();

/// Peak resident set size of this process [kB] (getrusage).
long PeakRssKb();

/// The first line of /proc/loadavg, trimmed (empty if it cannot be read).
std::string ReadLoadavg();

/// Runs `argv[0]` (looked up on PATH if it has no '/') with `argv`, no shell.
/// Its standard output is returned; standard error goes to `stderr_path`
/// (empty: inherited). @throws std::runtime_error if it cannot be started,
/// exits non-zero or is killed.
std::string RunProgram(const std::vector<std::string>& argv, const std::string& stderr_path = "");
/// True if `program` can be found on PATH (or is an executable path).
bool ProgramExists(const std::string& program);

/// The path of the running executable (/proc/self/exe).
std::string SelfExecutable();

}  // namespace tra::bench
