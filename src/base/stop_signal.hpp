// The stop request of a long computation: SIGINT or SIGTERM (the first one)
// raises a flag the computation polls between units of work, so it can save
// what it finished and exit cleanly; a second signal ends the process the
// default way.
#pragma once

namespace tra {

/// Installs the SIGINT and SIGTERM handlers for its lifetime (clearing the
/// flag) and restores the previous ones when destroyed. One at a time.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  /// The signal caught since construction (SIGINT, SIGTERM), or 0.
  static int Caught();

 private:
  struct Saved;
  Saved* saved_;
};

}  // namespace tra
