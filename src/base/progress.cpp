#include "base/progress.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace tra {
namespace {
using Clock = std::chrono::steady_clock;
}

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  std::ostringstream os;
  if (s >= 3600) {
    os << s / 3600 << "h" << std::setw(2) << std::setfill('0') << (s % 3600) / 60 << "m";
  } else if (s >= 60) {
    os << s / 60 << "m" << std::setw(2) << std::setfill('0') << s % 60 << "s";
  } else {
    os << s << "s";
  }
  return os.str();
}

double Progress::DefaultLineInterval() {
  const char* text = std::getenv("TRA_PROGRESS_INTERVAL_S");
  if (!text) return 5.0;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  return end != text && *end == '\0' && v >= 0.01 && v <= 3600 ? v : 5.0;
}

Progress::Mode Progress::Auto(std::ostream& err, Mode otherwise) {
  if (&err != &std::cerr) return Mode::kOff;
  return ::isatty(STDERR_FILENO) ? Mode::kTerminal : otherwise;
}

Progress::Progress(std::ostream& err, Mode mode, std::string label, std::uint64_t total, std::string unit,
                   std::uint64_t start, double line_interval_s)
    : err_(err), mode_(mode), label_(std::move(label)), unit_(std::move(unit)),
      total_(total), start_(start), interval_s_(line_interval_s), begin_(Clock::now()), last_(begin_),
      last_done_(start) {}

Progress::~Progress() { Finish(); }

std::string Progress::Line(std::uint64_t done, const std::string& detail, double elapsed) const {
  std::ostringstream os;
  os << label_ << ": ";
  const double rate = elapsed > 0 ? static_cast<double>(done - std::min(done, start_)) / elapsed : 0;
  if (total_ > 0) {
    constexpr int kWidth = 30;
    const std::uint64_t shown = std::min(done, total_);
    const int filled = static_cast<int>(kWidth * static_cast<double>(shown) / static_cast<double>(total_));
    std::string bar(static_cast<size_t>(filled), '#');
    bar.resize(kWidth, '.');
    const double eta = rate > 0 ? static_cast<double>(total_ - shown) / rate : -1;
    os << "[" << bar << "] " << shown << "/" << total_ << " " << unit_ << "  " << std::fixed << std::setprecision(1)
       << rate << " " << unit_ << "/s  ETA " << FormatDuration(eta);
  } else {
    os << done << " " << unit_ << ", " << std::fixed << std::setprecision(1) << elapsed << " s, " << rate << " "
       << unit_ << "/s";
  }
  if (!detail.empty()) os << "  " << detail;
  return os.str();
}

void Progress::Update(std::uint64_t done, const std::string& detail) {
  if (mode_ == Mode::kOff) return;
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;
  last_done_ = std::max(last_done_, done);
  last_detail_ = detail;
  const auto now = Clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  const double limit = mode_ == Mode::kTerminal ? 0.2 : interval_s_;
  if (shown_ && since < limit) return;
  if (!shown_ && mode_ == Mode::kLines && since < limit) return;
  last_ = now;
  shown_ = true;
  const std::string line = Line(last_done_, last_detail_, std::chrono::duration<double>(now - begin_).count());
  if (mode_ == Mode::kTerminal)
    err_ << "\r" << line << "   " << std::flush;
  else
    err_ << line << std::endl;
}

void Progress::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (mode_ == Mode::kTerminal && shown_) {
    const double elapsed = std::chrono::duration<double>(Clock::now() - begin_).count();
    err_ << "\r" << Line(last_done_, last_detail_, elapsed) << "   \n" << std::flush;
  }
  shown_ = false;
  mode_ = Mode::kOff;
}

}  // namespace tra
