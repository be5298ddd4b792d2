// A wall-clock guard for tests of code that used to hang: the work runs on
// its own thread; if it has not finished within the limit the test fails and
// the process ends (a spinning thread cannot be stopped), instead of ctest
// waiting for its own timeout.
#pragma once

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <memory>
#include <string>
#include <thread>

#include <gtest/gtest.h>

namespace tra::testing {

/// Runs `fn` and returns its result; ends the test process with a failure
/// naming `what` if it takes longer than `limit_s` seconds of wall time.
template <class Fn>
auto WithinSeconds(double limit_s, const std::string& what, Fn fn) -> decltype(fn()) {
  using R = decltype(fn());
  auto task = std::make_shared<std::packaged_task<R()>>(std::move(fn));
  std::future<R> result = task->get_future();
  std::thread([task] { (*task)(); }).detach();
  if (result.wait_for(std::chrono::duration<double>(limit_s)) != std::future_status::ready) {
    ADD_FAILURE() << what << ": still running after " << limit_s << " s (a hang)";
    std::fprintf(stderr, "%s: still running after %g s (a hang); ending the test process\n", what.c_str(), limit_s);
    std::fflush(stderr);
    std::_Exit(1);
  }
  return result.get();
}

}  // namespace tra::testing
