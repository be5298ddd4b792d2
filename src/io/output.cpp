#include "io/output.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "io/options.hpp"

namespace fs = std::filesystem;

namespace tra {

void EnsureWritableDir(const std::string& dir) {
  if (dir.empty()) throw std::invalid_argument("--out must name a folder");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::invalid_argument("--out " + dir + ": cannot create the folder: " + ec.message());
  if (!fs::is_directory(dir, ec)) throw std::invalid_argument("--out " + dir + ": is not a folder");
  const std::string probe = dir + "/.tra-write-test-" + std::to_string(::getpid());
  std::FILE* f = std::fopen(probe.c_str(), "w");
  if (!f) throw std::invalid_argument("--out " + dir + ": folder is not writable: " + std::strerror(errno));
  std::fclose(f);
  std::remove(probe.c_str());
}

AtomicFile::AtomicFile(std::string final_path) : final_path_(std::move(final_path)) {
  // Unique per process and per file object, so threads writing into one
  // folder never share a temporary name.
  static std::atomic<unsigned long> counter{0};
  temp_path_ = final_path_ + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1));
  file_ = std::fopen(temp_path_.c_str(), "w");
  if (!file_) throw std::runtime_error("cannot write " + temp_path_ + ": " + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (file_) {
    std::fclose(file_);
    std::remove(temp_path_.c_str());
  }
}

void AtomicFile::Commit(const std::string& path) {
  const std::string target = path.empty() ? final_path_ : path;
  const bool write_ok = std::fflush(file_) == 0 && !std::ferror(file_);
  const bool close_ok = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!write_ok || !close_ok) {
    std::remove(temp_path_.c_str());
    throw std::runtime_error("cannot write " + target + ": " + std::strerror(errno));
  }
  if (std::rename(temp_path_.c_str(), target.c_str()) != 0) {
    std::remove(temp_path_.c_str());
    throw std::runtime_error("cannot rename to " + target + ": " + std::strerror(errno));
  }
}

void WriteFileAtomically(const std::string& path, const std::string& text) {
  AtomicFile f(path);
  std::fwrite(text.data(), 1, text.size(), f.get());
  f.Commit();
}

TrajectoryWriter::TrajectoryWriter(const std::string& dir) : dir_(dir), file_(dir + "/trajectory.csv") {
  std::fputs(kTrajectoryHeader, file_.get());
  std::fputc('\n', file_.get());
}

void TrajectoryWriter::Write(const TrajectoryRow& r) {
  std::fprintf(file_.get(), "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n", r.t,
               r.phi, r.phi_dot, r.l_m, r.l_m_dot, r.phi_ref, r.phi_meas, r.u_cmd, r.u, r.s, r.f_hat, r.f_r,
               r.mass_mode);
}

void TrajectoryWriter::Commit() { file_.Commit(); }
void TrajectoryWriter::CommitPartial() { file_.Commit(dir_ + "/trajectory.partial.csv"); }

namespace {
nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
nlohmann::json Optional(const std::optional<double>& v) { return v ? Number(*v) : nlohmann::json(nullptr); }
}  // namespace

nlohmann::json MetricsJson(const Metrics& m) {
  return {{"rmse_rad", Number(m.rmse_rad)},
          {"rmse_deg", Number(m.rmse_deg)},
          {"effort", Number(m.effort)},
          {"tv_u", Number(m.tv_u)},
          {"max_abs_u", Number(m.max_abs_u)},
          {"saturated_fraction", Number(m.saturated_fraction)},
          {"overshoot_pct", Optional(m.overshoot_pct)},
          {"settling_time", Optional(m.settling_time)}};
}

nlohmann::json SummaryJson(const Params& params, const SimResult& result) {
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : result.events) events.push_back({{"t", e.t}, {"kind", EventName(e.kind)}});
  nlohmann::json j;
  j["status"] = StatusName(result.status);
  j["message"] = result.message;
  j["t_fail"] = Number(result.t_fail);
  j["rows"] = result.rows;
  j["metrics"] = MetricsJson(result.metrics);
  j["parameters"] = ResolvedParameters(params);
  j["events"] = events;
  j["solver"] = {{"steps", result.stats.steps},
                 {"rhs_evals", result.stats.rhs_evals},
                 {"root_evals", result.stats.root_evals},
                 {"reinits", result.stats.reinits},
                 {"err_test_fails", result.stats.err_test_fails},
                 {"nonlin_conv_fails", result.stats.nonlin_conv_fails}};
  return j;
}

}  // namespace tra
