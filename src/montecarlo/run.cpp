#include "montecarlo/run.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "base/bytes.hpp"
#include "io/csv.hpp"
#include "io/noise_file.hpp"
#include "model/options.hpp"
#include "model/plant.hpp"

namespace tra::montecarlo {
namespace {

// Per-run quantities the simulator does not compute, from the grid rows.
struct RowMonitor {
  const std::vector<double>* times = nullptr;
  std::vector<double>* envelope = nullptr;
  size_t next = 0;
  double max_abs_phi = 0, max_abs_e = 0, last_e = kUnset;
  DepartureMonitor departure;

  explicit RowMonitor(DepartureMonitor d) : departure(d) {}

  void operator()(const TrajectoryRow& row) {
    const double e = row.phi - row.phi_ref;
    max_abs_phi = std::fmax(max_abs_phi, std::fabs(row.phi));
    max_abs_e = std::fmax(max_abs_e, std::fabs(e));
    last_e = e;
    departure.Add(row.t, e);
    while (next < times->size() && row.t >= (*times)[next] - 1e-9 * (1.0 + (*times)[next]))
      (*envelope)[next++] = RadToDeg(e);
  }
};

// Messages go into one CSV field: line breaks become blanks here, so that
// the record and its runs.csv row hold the same text.
std::string OneLine(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  return text;
}

// A metric in runs.csv: the exact value, empty when missing (NaN); an infinity
// is written as inf (ExactCell would leave it empty).
std::string MetricCell(double v) { return std::isnan(v) ? std::string() : FormatDouble(v); }

}  // namespace

std::vector<double> EnvelopeTimes(const Study& study) {
  const int p = study.mc.envelope_points;
  const double t_end = static_cast<double>(study.base.GridIntervals()) * study.base.GridStep();
  std::vector<double> times(static_cast<size_t>(p));
  for (int j = 0; j < p; ++j) times[static_cast<size_t>(j)] = t_end * static_cast<double>(j) / static_cast<double>(p - 1);
  return times;
}

namespace {

// The metrics of a completed run: the simulator's and the monitor's.
void FillMetrics(const SimResult& result, const RowMonitor& monitor, Outcome& out) {
  const Metrics& m = result.metrics;
  out.metrics[kRmseDeg] = m.rmse_deg;
  out.metrics[kRmseRad] = m.rmse_rad;
  out.metrics[kEffort] = m.effort;
  out.metrics[kTvU] = m.tv_u;
  out.metrics[kMaxAbsU] = m.max_abs_u;
  out.metrics[kSaturatedFraction] = m.saturated_fraction;
  out.metrics[kOvershootPct] = m.overshoot_pct ? *m.overshoot_pct : kUnset;
  out.metrics[kSettlingTime] = m.settling_time ? *m.settling_time : kUnset;
  out.metrics[kMaxAbsPhiDeg] = RadToDeg(monitor.max_abs_phi);
  out.metrics[kMaxAbsEDeg] = RadToDeg(monitor.max_abs_e);
  out.metrics[kFinalAbsEDeg] = RadToDeg(std::fabs(monitor.last_e));
  out.metrics[kDepartureDeg] = monitor.departure.departure_deg();
  out.metrics[kMassEvents] = static_cast<double>(result.events.size());
  for (double& v : out.metrics)
    if (!std::isfinite(v)) v = kUnset;
}

}  // namespace

DepartureMonitor::DepartureMonitor(double t_end, double window)
    : from_(t_end - window - 1e-9 * (1.0 + std::fabs(t_end))) {}

void DepartureMonitor::Add(double t, double error_rad) {
  if (t >= from_) min_abs_error_ = std::fmin(min_abs_error_, std::fabs(error_rad));
}

double DepartureMonitor::departure_deg() const {
  return std::isfinite(min_abs_error_) ? RadToDeg(min_abs_error_) : kUnset;
}

bool LostControl(double departure_deg, double band_deg) { return departure_deg > band_deg; }

Outcome SimulateParams(const Params& p, double loss_window, Simulator& simulator,
                       const std::vector<double>& envelope_times,
                       const std::function<void(const TrajectoryRow&)>* tap, SimResult* result_out,
                       Differentiation* differentiate, const requirements::StudyRequirements* requirements) {
  Outcome out;
  out.envelope.assign(envelope_times.size(), kUnset);
  const bool with_requirements = requirements && !requirements->empty();
  if (with_requirements) out.robustness = requirements::NotEvaluated(requirements->size());
  try {
    p.Validate();
  } catch (const std::invalid_argument& e) {
    out.status = Status::kInvalidParameters;
    out.message = OneLine(e.what());
    return out;
  }
  RowMonitor monitor(DepartureMonitor(static_cast<double>(p.GridIntervals()) * p.GridStep(), loss_window));
  monitor.times = &envelope_times;
  monitor.envelope = &out.envelope;
  try {
    const auto noise = ReadRunNoise(p);
    const std::vector<NoiseSample>* noise_ptr = noise ? &*noise : nullptr;
    // One recorder per thread, its buffers kept from run to run.
    thread_local requirements::SignalRecorder recorder;
    if (with_requirements) recorder.Reset(*requirements);
    requirements::SignalRecorder* r = with_requirements ? &recorder : nullptr;
    const RowObserver observer = (tap || r) ? RowObserver([&monitor, tap, r](const TrajectoryRow& row) {
      monitor(row);
      if (r) r->Add(row);
      if (tap) (*tap)(row);
    })
                                            : RowObserver([&monitor](const TrajectoryRow& row) { monitor(row); });
    SimResult result;
    if (differentiate) {
      result = simulator.Differentiate(p, differentiate->options, *differentiate->out, observer, {}, noise_ptr);
    } else {
      result = simulator.Run(p, observer, noise_ptr);
    }
    if (r) out.robustness = r->Robustness(result);
    if (result_out) *result_out = result;
    out.status = result.status;
    out.message = OneLine(result.message);
    if (result.ok()) {
      FillMetrics(result, monitor, out);
    } else {
      std::fill(out.envelope.begin() + static_cast<long>(std::min(out.envelope.size(), monitor.next)),
                out.envelope.end(), kUnset);
    }
  } catch (const std::exception& e) {
    out.status = Status::kError;
    out.message = OneLine(e.what());
    out.envelope.assign(envelope_times.size(), kUnset);
    if (with_requirements) out.robustness = requirements::NotEvaluated(requirements->size());
  }
  return out;
}

RunRecord SimulateSample(const Study& study, const Sampler& sampler, std::uint64_t run, Simulator& simulator,
                         const std::vector<double>& envelope_times, const RowTap* tap, std::vector<SimResult>* results,
                         Differentiation* differentiate) {
  RunRecord record;
  if (results) results->assign(study.mc.controllers.size(), SimResult());
  record.run = run;
  record.outcomes.resize(study.mc.controllers.size());
  Params sample;
  std::string sample_error;
  try {
    sample = SampleParams(study, sampler, run, record.inputs);
  } catch (const std::exception& e) {
    sample_error = e.what();
  }
  record.seed = StudyNoiseSeed(study, run);
  for (size_t c = 0; c < study.mc.controllers.size(); ++c) {
    Outcome& out = record.outcomes[c];
    if (!sample_error.empty()) {
      out.envelope.assign(envelope_times.size(), kUnset);
      if (!study.requirements.empty()) out.robustness.assign(study.requirements.size(), kUnset);
      out.status = Status::kInvalidParameters;
      out.message = OneLine(sample_error);
      continue;
    }
    const std::function<void(const TrajectoryRow&)> row_tap = [tap, c](const TrajectoryRow& row) { (*tap)(c, row); };
    out = SimulateParams(WithController(sample, study.mc.controllers[c]), study.mc.loss_window, simulator,
                         envelope_times, tap ? &row_tap : nullptr, results ? &(*results)[c] : nullptr, differentiate,
                         &study.requirements);
  }
  return record;
}

std::string LossOfControlRule(const McOptions& mc) {
  return "the tracking error |phi - phi_d| stays above " + FormatDouble(mc.loss_band_deg) +
         " deg (mc.loss_band_deg) throughout the last " + FormatDouble(mc.loss_window) +
         " s (mc.loss_window) of the run";
}

bool LostControl(const Study& study, const Outcome& outcome) {
  return outcome.ok() && LostControl(outcome.metrics[kDepartureDeg], study.mc.loss_band_deg);
}

requirements::StudyRequirement LossOfControlRequirement(const Study& study) {
  const double t_end = static_cast<double>(study.base.GridIntervals()) * study.base.GridStep();
  const double from = std::fmax(0.0, t_end - study.mc.loss_window);
  requirements::Formula formula = requirements::ParseRequirement(
      kKeptControl, "not always[" + FormatDouble(from) + ",] abs(e_deg) > " + FormatDouble(study.mc.loss_band_deg));
  std::string text = requirements::CanonicalText(formula);
  return {std::move(formula), std::move(text), "mc.loss_window, mc.loss_band_deg", {}};
}

std::uint64_t FailureBits(const Study& study, const Outcome& outcome) {
  if (!outcome.ok()) return 1;
  std::uint64_t bits = 0;
  for (size_t r = 0; r < study.mc.fail_if.size() && r < 63; ++r) {
    const Requirement& req = study.mc.fail_if[r];
    if (req.Violated(outcome.metrics[static_cast<size_t>(req.metric)])) bits |= std::uint64_t{1} << (r + 1);
  }
  return bits;
}

std::string RunsCsvHeader(const Study& study) {
  std::string h = "run,controller,seed";
  for (const auto& input : study.inputs) h += "," + input.option;
  h += ",status,failed,lost_control";
  for (int m = 0; m < kMetricCount; ++m) h += std::string(",") + MetricName(m);
  for (const auto& r : study.requirements) h += ",rho_" + r.name();
  return h + ",message\n";
}

std::string RunsCsvRows(const Study& study, const RunRecord& record) {
  std::string rows;
  for (size_t c = 0; c < record.outcomes.size(); ++c) {
    const Outcome& out = record.outcomes[c];
    rows += std::to_string(record.run) + "," + ControllerName(study.mc.controllers[c]) + "," +
            std::to_string(record.seed);
    for (size_t j = 0; j < study.inputs.size(); ++j) rows += "," + (j < record.inputs.size() ? record.inputs[j] : "");
    rows += "," + std::string(StatusName(out.status)) + "," + (FailureBits(study, out) ? "1" : "0") + "," +
            (out.ok() ? (LostControl(study, out) ? "1" : "0") : "");
    for (double v : out.metrics) rows += "," + MetricCell(v);
    for (size_t r = 0; r < study.requirements.size(); ++r)
      rows += "," + (r < out.robustness.size() ? MetricCell(out.robustness[r]) : std::string());
    rows += "," + (out.message.empty() ? std::string() : QuotedCsvField(out.message)) + "\n";
  }
  return rows;
}

void ReadRunsCsv(const std::string& path, const Study& study, std::uint64_t max_runs,
                 const std::function<void(const RunRecord&)>& fn, std::uint64_t first_run) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be opened for reading");
  std::string line;
  long number = 0;
  auto fail = [&](const std::string& what) { throw std::runtime_error(path + ":" + std::to_string(number) + ": " + what); };
  std::string header = RunsCsvHeader(study);
  header.pop_back();
  if (!std::getline(in, line) || line != header) {
    number = 1;
    fail("header does not match the study (expected '" + header + "')");
  }
  number = 1;
  const size_t controllers = study.mc.controllers.size();
  const size_t inputs = study.inputs.size();
  const size_t requirements = study.requirements.size();
  const size_t fields_expected = 3 + inputs + 3 + kMetricCount + requirements + 1;
  RunRecord record;
  std::uint64_t runs_read = 0;
  while (runs_read < max_runs && std::getline(in, line)) {
    ++number;
    std::vector<std::string> f;
    try {
      f = SplitCsvLine(line);
    } catch (const std::runtime_error& e) {
      fail(e.what());
    }
    if (f.size() != fields_expected)
      fail("expected " + std::to_string(fields_expected) + " fields, found " + std::to_string(f.size()));
    const size_t c = record.outcomes.size();
    const std::uint64_t run = std::stoull(f[0]);
    if (run != first_run + runs_read) fail("expected run " + std::to_string(first_run + runs_read) + ", found " + f[0]);
    if (f[1] != ControllerName(study.mc.controllers[c]))
      fail(std::string("expected controller ") + ControllerName(study.mc.controllers[c]) + ", found " + f[1]);
    if (c == 0) {
      record.run = run;
      record.seed = std::stoull(f[2]);
      record.inputs.assign(f.begin() + 3, f.begin() + 3 + static_cast<long>(inputs));
    }
    Outcome out;
    try {
      out.status = ParseStatus(f[3 + inputs]);
    } catch (const std::invalid_argument& e) {
      fail(e.what());
    }
    for (int m = 0; m < kMetricCount; ++m) {
      const std::string& v = f[3 + inputs + 3 + static_cast<size_t>(m)];
      out.metrics[static_cast<size_t>(m)] = v.empty() ? kUnset : ParseDouble(MetricName(m), v);
    }
    if (requirements > 0) out.robustness.assign(requirements, kUnset);
    for (size_t r = 0; r < requirements; ++r) {
      const std::string& v = f[3 + inputs + 3 + kMetricCount + r];
      if (v == "inf" || v == "-inf")
        out.robustness[r] = v == "inf" ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
      else if (!v.empty())
        out.robustness[r] = ParseDouble("rho_" + study.requirements[r].name(), v);
    }
    out.message = f.back();
    record.outcomes.push_back(std::move(out));
    if (record.outcomes.size() == controllers) {
      fn(record);
      record = RunRecord();
      ++runs_read;
    }
  }
  if (!record.outcomes.empty()) fail("run " + std::to_string(record.run) + " lacks the rows of some controllers");
  if (in.bad()) fail("read error");
}

void AppendRecord(const RunRecord& r, std::string& b) {
  PutU64(b, r.run);
  PutU64(b, r.seed);
  PutU64(b, r.inputs.size());
  for (const auto& s : r.inputs) PutString(b, s);
  PutU64(b, r.outcomes.size());
  for (const auto& o : r.outcomes) {
    PutString(b, StatusName(o.status));
    PutString(b, o.message);
    for (double v : o.metrics) PutF64(b, v);
    PutU64(b, o.envelope.size());
    for (double v : o.envelope) PutF64(b, v);
    PutU64(b, o.robustness.size());
    for (double v : o.robustness) PutF64(b, v);
  }
}

RunRecord ReadRecord(const std::string& b, size_t& o) {
  RunRecord r;
  r.run = GetU64(b, o);
  r.seed = GetU64(b, o);
  const std::uint64_t inputs = GetU64(b, o);
  if (inputs > b.size()) throw std::runtime_error("malformed record");
  for (std::uint64_t i = 0; i < inputs; ++i) r.inputs.push_back(GetString(b, o));
  const std::uint64_t outcomes = GetU64(b, o);
  if (outcomes > b.size()) throw std::runtime_error("malformed record");
  for (std::uint64_t c = 0; c < outcomes; ++c) {
    Outcome out;
    out.status = ParseStatus(GetString(b, o));
    out.message = GetString(b, o);
    for (double& v : out.metrics) v = GetF64(b, o);
    const std::uint64_t n = GetU64(b, o);
    if (n > b.size()) throw std::runtime_error("malformed record");
    out.envelope.resize(n);
    for (double& v : out.envelope) v = GetF64(b, o);
    const std::uint64_t k = GetU64(b, o);
    if (k > b.size()) throw std::runtime_error("malformed record");
    out.robustness.resize(k);
    for (double& v : out.robustness) v = GetF64(b, o);
    r.outcomes.push_back(std::move(out));
  }
  return r;
}

std::string Hex64(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::uint64_t Fnv1a(const char* data, size_t size, std::uint64_t hash) {
  for (size_t i = 0; i < size; ++i) {
    hash ^= static_cast<unsigned char>(data[i]);
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

}  // namespace tra::montecarlo
