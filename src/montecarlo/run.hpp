// One sample of a study: its inputs, and for every controller the outcome of
// the simulation (status, message, metrics, the error at the envelope's time
// points). Also the runs.csv row format and the byte encoding that carries
// records between MPI ranks.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "montecarlo/sampler.hpp"
#include "montecarlo/study.hpp"
#include "sim/simulator.hpp"

namespace tra::montecarlo {

/// What became of one (run, controller).
struct Outcome {
  /// ok, solver_failure, non_finite, invalid_parameters (the sampled values
  /// were refused) or error (an unexpected exception in the simulator: a bug,
  /// reported rather than lost).
  Status status = Status::kError;
  std::string message;  ///< empty when ok
  std::array<double, kMetricCount> metrics;  ///< NaN where not available (every metric of a failed run)
  /// phi - phi_d [deg] at the envelope's time points; NaN after a failure.
  std::vector<double> envelope;
  /// The robustness of each of the study's requirements (in their order):
  /// rho over the run's grid rows, +-inf resting on empty windows, NaN when
  /// the run did not complete; empty in a study without requirements.
  std::vector<double> robustness;
  bool ok() const { return status == Status::kOk; }
  Outcome() { metrics.fill(kUnset); }
};

struct RunRecord {
  std::uint64_t run = 0;
  std::uint64_t seed = 0;               ///< sensor.seed of the run
  std::vector<std::string> inputs;      ///< the sampled values as applied, one per uncertain input
  std::vector<Outcome> outcomes;        ///< one per mc.controllers, in that order
};

/// The time points of the envelope: t_j = j * T / (P - 1), j = 0..P-1, with
/// T the nominal sim.t_end and P = mc.envelope_points; each run reports the
/// first grid row at or after t_j.
std::vector<double> EnvelopeTimes(const Study& study);

/// Receives every grid row of controller c's simulation (replay: the full trajectory).
using RowTap = std::function<void(size_t controller, const TrajectoryRow& row)>;

/// Asks for a run with the derivatives of its metrics (Simulator::Differentiate), by the parameters'
/// sim.method; its metrics are those of that run, the plain run's where out->plain_values.
struct Differentiation {
  std::vector<std::string> options;  ///< the numeric options, e.g. "controller.k1"
  tra::Sensitivity* out = nullptr;   ///< receives the derivatives (left as is when the parameters are refused)
};

/// Simulates sample `run` with every controller on `simulator` (one per
/// thread). Never throws for a bad sample: every failure is an outcome.
/// @param differentiate if set (one controller only), the run is differentiated.
/// @param envelope_times from EnvelopeTimes (empty: no envelope).
/// @param tap if set, also gets every row (it observes; nothing changes).
/// @param results if set, receives each controller's SimResult (a default
///        one where the run never started).
RunRecord SimulateSample(const Study& study, const Sampler& sampler, std::uint64_t run, Simulator& simulator,
                         const std::vector<double>& envelope_times, const RowTap* tap = nullptr,
                         std::vector<SimResult>* results = nullptr, Differentiation* differentiate = nullptr);

/// Simulates one parameter set (controller chosen) on `simulator`: never
/// throws for bad parameters or a failed integration, every failure is an
/// outcome. `tap` (if set) sees every grid row; `result` (if set) receives the
/// SimResult (left as is when the parameters are refused); `loss_window` is
/// the window of departure_deg (the study's mc.loss_window); `requirements`
/// (if set and not empty) gives the outcome's robustness values, from the
/// columns they read of the run's grid rows.
Outcome SimulateParams(const Params& params, double loss_window, Simulator& simulator,
                       const std::vector<double>& envelope_times,
                       const std::function<void(const TrajectoryRow&)>* tap = nullptr, SimResult* result = nullptr,
                       Differentiation* differentiate = nullptr,
                       const requirements::StudyRequirements* requirements = nullptr);

/// A parameter set of SimulateParamsBatch with SimulateParams's other arguments.
struct ParamsRun {
  Params params;  ///< controller chosen
  double loss_window = 0;
  const requirements::StudyRequirements* requirements = nullptr;
};

/// SimulateParams for each run, with the same outcomes, the runs in `lanes`
/// on `simulator` (Simulator::RunBatch; 0 = auto, sim.lanes): no tap, no
/// derivatives, no SimResult.
std::vector<Outcome> SimulateParamsBatch(const std::vector<ParamsRun>& runs, Simulator& simulator,
                                         const std::vector<double>& envelope_times, int lanes);

/// Sample `run` of `study` drawn by `sampler`.
struct StudySample {
  const Study* study = nullptr;
  const Sampler* sampler = nullptr;
  std::uint64_t run = 0;
};

/// SimulateSample for each sample, with the same records, their runs in
/// `lanes` (SimulateParamsBatch).
std::vector<RunRecord> SimulateSamples(const std::vector<StudySample>& samples, Simulator& simulator,
                                       const std::vector<double>& envelope_times, int lanes);

/// The samples of a work item of `runs` samples on `threads` threads with
/// `lanes` lanes: 1 without lanes; else enough for the lanes to stay busy
/// (up to 8 samples per lane) and at least 4 items per thread.
size_t SamplesPerItem(int lanes, size_t runs, size_t threads);

/// The departure of a run from its reference, from its grid rows one at a
/// time: the smallest |phi(t_k) - phi_d(t_k)| [deg] over the rows with
/// t_k >= t_end - window (the whole run when the window is longer). A run
/// that keeps control comes back near its reference at some time of that
/// window; a run that lost it stays away throughout.
class DepartureMonitor {
 public:
  /// @param t_end the time of the run's last grid row [s]; @param window [s].
  DepartureMonitor(double t_end, double window);
  /// Grid row at time t [s] with tracking error phi - phi_d [rad].
  void Add(double t, double error_rad);
  /// NaN before the first row of the window.
  double departure_deg() const;

 private:
  double from_;
  double min_abs_error_ = std::numeric_limits<double>::infinity();
};

/// The loss-of-control rule of docs/model.md section 11: a sustained
/// departure, departure_deg > band_deg (mc.loss_band_deg). A large transient
/// that recovers within the band before the last mc.loss_window seconds end
/// is kept control; a run that ends far off its reference lost it.
bool LostControl(double departure_deg, double band_deg);

/// The rule in words with the study's values, the one text every report and
/// summary uses: "the tracking error |phi - phi_d| stays above 5 deg
/// (mc.loss_band_deg) throughout the last 2 s (mc.loss_window) of the run".
std::string LossOfControlRule(const McOptions& mc);

/// Loss of control of an outcome: it completed and LostControl(its
/// departure_deg, mc.loss_band_deg). Such a run is far outside the regime the
/// controllers were designed for (its overshoot and settling time say nothing
/// of the controller), so its metrics are summarised apart. A run that did
/// not complete is a fault, neither kept nor lost.
bool LostControl(const Study& study, const Outcome& outcome);

/// The loss-of-control rule as a requirement, the rule of LostControl written
/// once as a formula: `kept_control = not always[T,] abs(e_deg) > B` with
/// T = max(0, t_end - mc.loss_window), t_end the time of the nominal run's
/// last grid row, and B = mc.loss_band_deg. Its robustness is
/// B - departure_deg (up to the rounding of the degrees), so it is violated
/// (rho < 0) exactly when LostControl holds. The window is counted from t = 0:
/// it is the rule of a study whose runs all end at the nominal t_end (one
/// without sim.t_end among its uncertain inputs).
/// A study with a [requirements] section has this one added last (MakeStudy):
/// its rho_kept_control column and p_violation appear like any requirement's,
/// and the name is reserved (a study that defines it is refused). DIR/study.ini
/// does not write it: it is added again from the two keys.
requirements::StudyRequirement LossOfControlRequirement(const Study& study);
/// The name of LossOfControlRequirement.
inline constexpr const char* kKeptControl = "kept_control";

/// The controller's failure of the requirements: not ok, or any clause violated.
/// Bit 0: fault (status other than ok); bit 1 + r: clause r violated (ok runs only).
std::uint64_t FailureBits(const Study& study, const Outcome& outcome);

/// runs.csv: header and the rows of one record (one per controller):
/// run,controller,seed,<uncertain options...>,status,failed,lost_control,<metrics...>,<rho_NAME...>,message
/// (lost_control: 1 or 0 for a completed run, empty for a fault; one
/// rho_NAME per requirement, the run's robustness, inf or -inf when it rests
/// on empty windows, empty for a fault; a study without requirements has none)
/// Numbers in shortest round-trip form (they read back to the same double),
/// missing values empty, the message in double quotes (quotes doubled).
std::string RunsCsvHeader(const Study& study);
std::string RunsCsvRows(const Study& study, const RunRecord& record);

/// Reads the rows of runs.csv back into records (envelope not included:
/// it is not in runs.csv). Calls `fn` with each complete record in order.
/// @throws std::runtime_error naming the file and line if a row does not
///         match the study (header, run order, controller order).
/// The rows must be of runs first_run, first_run + 1, ... (a shard's runs.csv starts at its first run).
void ReadRunsCsv(const std::string& path, const Study& study, std::uint64_t max_runs,
                 const std::function<void(const RunRecord&)>& fn, std::uint64_t first_run = 0);

/// Byte encoding of records (MPI gathers), envelope included.
void AppendRecord(const RunRecord& record, std::string& bytes);
/// @throws std::runtime_error on malformed input.
RunRecord ReadRecord(const std::string& bytes, size_t& offset);

/// FNV-1a 64 of bytes (checkpoint consistency checks, StudyHash).
std::uint64_t Fnv1a(const char* data, size_t size, std::uint64_t hash = 0xcbf29ce484222325ULL);
/// A hash as 16 lower-case hexadecimal digits.
std::string Hex64(std::uint64_t hash);

}  // namespace tra::montecarlo
