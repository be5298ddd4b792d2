// Files a run writes: trajectory.csv (streamed, 17 significant digits) and
// summary.json, each written under a temporary name and renamed into place,
// so that a failed run never leaves a half-written file or touches an
// earlier run's results.
#pragma once

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "model/params.hpp"
#include "sim/result.hpp"

namespace tra {

/// Creates DIR if needed and checks that a file can be created in it.
/// @throws std::invalid_argument "--out DIR: ..." otherwise.
void EnsureWritableDir(const std::string& dir);

/// A file written under a temporary name in the same folder, renamed to its
/// final name by Commit(); removed by the destructor if never committed.
class AtomicFile {
 public:
  explicit AtomicFile(std::string final_path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  std::FILE* get() { return file_; }
  /// Closes and renames to `path` (default: the final path given).
  void Commit(const std::string& path = "");

 private:
  std::string final_path_, temp_path_;
  std::FILE* file_ = nullptr;
};

/// Writes text to `path` atomically.
void WriteFileAtomically(const std::string& path, const std::string& text);

/// trajectory.csv header, exactly.
constexpr const char* kTrajectoryHeader =
    "t,phi,phi_dot,l_m,l_m_dot,phi_ref,phi_meas,u_cmd,u,s,f_hat,f_r,mass_mode";

/// Streams rows to a temporary file; Commit() renames it to trajectory.csv,
/// CommitPartial() to trajectory.partial.csv.
class TrajectoryWriter {
 public:
  explicit TrajectoryWriter(const std::string& dir);
  void Write(const TrajectoryRow& row);
  void Commit();
  void CommitPartial();

 private:
  std::string dir_;
  AtomicFile file_;
};

/// summary.json of one run: status, metrics, resolved parameters, events and
/// solver statistics.
nlohmann::json SummaryJson(const Params& params, const SimResult& result);

/// Metrics as JSON (NaN and absent values as null).
nlohmann::json MetricsJson(const Metrics& m);

}  // namespace tra
