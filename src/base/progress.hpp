// Progress of a long command on stderr: on a terminal one line redrawn in
// place (at most five times a second); elsewhere (a pipe, a log file, CI) a
// line every few seconds (done/total, rate, ETA).
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <ostream>
#include <string>

namespace tra {

class Progress {
 public:
  enum class Mode {
    kOff,
    kTerminal,  ///< redraw one line in place
    kLines,     ///< one line every `line_interval_s`
  };

  /// @param label e.g. "tra montecarlo"
  /// @param total the number of items, 0 if not known in advance
  /// @param unit what is counted, e.g. "runs"
  /// @param start items already done before this session (resume): the rate counts from there
  Progress(std::ostream& err, Mode mode, std::string label, std::uint64_t total, std::string unit,
           std::uint64_t start = 0, double line_interval_s = DefaultLineInterval());
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Seconds between lines in line mode: 5, or TRA_PROGRESS_INTERVAL_S from
  /// the environment (0.01 to 3600; for logs that want more or fewer lines).
  static double DefaultLineInterval();

  /// The mode for `err`: off unless it is std::cerr; then terminal when stderr
  /// is a terminal, otherwise `otherwise` (lines every few seconds; in-process
  /// callers such as the tests pass their own stream and get no progress).
  static Mode Auto(std::ostream& err, Mode otherwise = Mode::kLines);

  /// Reports `done` items and an optional detail (e.g. "best J 0.97"). Thread-safe;
  /// cheap when nothing is drawn (rate-limited, and a busy drawer is skipped).
  void Update(std::uint64_t done, const std::string& detail = "");
  /// Draws the last state once more and ends the line (terminal mode).
  void Finish();
  bool enabled() const { return mode_ != Mode::kOff; }

 private:
  std::string Line(std::uint64_t done, const std::string& detail, double elapsed) const;

  std::ostream& err_;
  Mode mode_;
  std::string label_, unit_;
  std::uint64_t total_, start_;
  double interval_s_;
  std::chrono::steady_clock::time_point begin_, last_;
  std::mutex mutex_;
  bool shown_ = false;
  std::uint64_t last_done_ = 0;
  std::string last_detail_;
};

/// "42s", "3m05s", "1h02m".
std::string FormatDuration(double seconds);

}  // namespace tra
