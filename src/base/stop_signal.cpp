#include "base/stop_signal.hpp"

#include <signal.h>

#include <atomic>
#include <csignal>
#include <cstring>

namespace tra {
namespace {

// Set by the handler: a lock-free atomic store is async-signal-safe.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal flag must be lock-free");

extern "C" void OnStopSignal(int sig) {
  if (g_signal.load() != 0) {
    // A second signal: stop at once, the default way.
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_signal.store(sig);
}

}  // namespace

struct StopSignals::Saved {
  struct sigaction old_int, old_term;
};

StopSignals::StopSignals() : saved_(new Saved) {
  g_signal.store(0);
  struct sigaction action;
  std::memset(&action, 0, sizeof action);
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, &saved_->old_int);
  sigaction(SIGTERM, &action, &saved_->old_term);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &saved_->old_int, nullptr);
  sigaction(SIGTERM, &saved_->old_term, nullptr);
  delete saved_;
}

int StopSignals::Caught() { return g_signal.load(); }

}  // namespace tra
