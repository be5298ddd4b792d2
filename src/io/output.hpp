// Files a run writes: trajectory.csv (streamed, 17 significant digits) and
// summary.json, each written under a temporary name and renamed into place
// (base/files.hpp), so that a failed run never leaves a half-written file or
// touches an earlier run's results.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/files.hpp"
#include "model/params.hpp"
#include "sim/result.hpp"
#include "sim/sensitivity.hpp"

namespace tra {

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

/// Streams the derivatives of a run's rows (sim.sensitivity) to a temporary
/// file; Commit() renames it to sensitivity.csv, CommitPartial() to
/// sensitivity.partial.csv. Header: t, then d<column>/d<option> for each
/// option and each of kTangentColumns; a row after the first obstruction has
/// empty derivative fields (they are not derivatives).
class SensitivityWriter {
 public:
  SensitivityWriter(const std::string& dir, const std::vector<std::string>& options);
  void Write(double t, const double* d, bool valid);
  void Commit();
  void CommitPartial();

 private:
  std::string dir_;
  size_t n_;
  AtomicFile file_;
};

/// The derivatives' part of summary.json: gradient_status ("ok" or the first
/// obstruction's reason, time and kind), gradient.<metric>.<option>,
/// gradient_metric_status (why a metric has none), gradient_events (each
/// transition's time derivative), gradient_obstruction.
void AddSensitivityJson(nlohmann::json& summary, const Sensitivity& sens);

/// summary.json of one run: status, metrics, resolved parameters, events and
/// solver statistics.
nlohmann::json SummaryJson(const Params& params, const SimResult& result);

/// Metrics as JSON (NaN and absent values as null).
nlohmann::json MetricsJson(const Metrics& m);

}  // namespace tra
