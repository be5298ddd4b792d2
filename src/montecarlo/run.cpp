#include "montecarlo/run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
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

namespace {

// A sample's record before its runs: its number, seed and inputs, and the parameters to run with every
// controller; none when the sampled values are refused (every outcome then says so).
std::optional<Params> StartRecord(const Study& study, const Sampler& sampler, std::uint64_t run,
                                  const std::vector<double>& envelope_times, RunRecord& record) {
  record.run = run;
  record.outcomes.resize(study.mc.controllers.size());
  std::optional<Params> sample;
  std::string sample_error;
  try {
    sample = SampleParams(study, sampler, run, record.inputs);
  } catch (const std::exception& e) {
    sample_error = e.what();
  }
  record.seed = StudyNoiseSeed(study, run);
  if (sample) return sample;
  for (Outcome& out : record.outcomes) {
    out.envelope.assign(envelope_times.size(), kUnset);
    if (!study.requirements.empty()) out.robustness.assign(study.requirements.size(), kUnset);
    out.status = Status::kInvalidParameters;
    out.message = OneLine(sample_error);
  }
  return std::nullopt;
}

// One run of SimulateParams on its way: what is known of its outcome, the
// monitor of its rows, its noise and its requirements' recorder, and the
// observer that feeds them.
struct PendingRun {
  Outcome out;
  std::optional<RowMonitor> monitor;
  std::optional<std::vector<NoiseSample>> noise;
  requirements::SignalRecorder* recorder = nullptr;
  RowObserver observer;
  const std::vector<NoiseSample>* noise_ptr() const { return noise ? &*noise : nullptr; }
};

// The outcome of a run that threw.
void Errored(PendingRun& run, const std::exception& e, const requirements::StudyRequirements* requirements) {
  Outcome& out = run.out;
  out.status = Status::kError;
  out.message = OneLine(e.what());
  out.envelope.assign(out.envelope.size(), kUnset);
  if (requirements && !requirements->empty()) out.robustness = requirements::NotEvaluated(requirements->size());
}

// The set-up of a run: false when it is not to be simulated (its outcome is final: refused parameters, or
// its noise file unreadable). `recorder` serves this run alone while it runs.
bool Prepare(PendingRun& run, const Params& p, double loss_window, const std::vector<double>& envelope_times,
             const std::function<void(const TrajectoryRow&)>* tap,
             const requirements::StudyRequirements* requirements, requirements::SignalRecorder& recorder) {
  Outcome& out = run.out;
  out.envelope.assign(envelope_times.size(), kUnset);
  const bool with_requirements = requirements && !requirements->empty();
  if (with_requirements) out.robustness = requirements::NotEvaluated(requirements->size());
  try {
    p.Validate();
  } catch (const std::invalid_argument& e) {
    out.status = Status::kInvalidParameters;
    out.message = OneLine(e.what());
    return false;
  }
  run.monitor.emplace(DepartureMonitor(static_cast<double>(p.GridIntervals()) * p.GridStep(), loss_window));
  RowMonitor& monitor = *run.monitor;
  monitor.times = &envelope_times;
  monitor.envelope = &out.envelope;
  try {
    run.noise = ReadRunNoise(p);
  } catch (const std::exception& e) {
    Errored(run, e, requirements);
    return false;
  }
  if (with_requirements) recorder.Reset(*requirements);
  requirements::SignalRecorder* r = with_requirements ? &recorder : nullptr;
  run.recorder = r;
  run.observer = (tap || r) ? RowObserver([&monitor, tap, r](const TrajectoryRow& row) {
    monitor(row);
    if (r) r->Add(row);
    if (tap) (*tap)(row);
  })
                            : RowObserver([&monitor](const TrajectoryRow& row) { monitor(row); });
  return true;
}

// The outcome of a run that returned `result`.
void Conclude(PendingRun& run, const SimResult& result, SimResult* result_out) {
  Outcome& out = run.out;
  if (run.recorder) out.robustness = run.recorder->Robustness(result);
  if (result_out) *result_out = result;
  out.status = result.status;
  out.message = OneLine(result.message);
  if (result.ok()) {
    FillMetrics(result, *run.monitor, out);
  } else {
    std::fill(out.envelope.begin() + static_cast<long>(std::min(out.envelope.size(), run.monitor->next)),
              out.envelope.end(), kUnset);
  }
}

}  // namespace

Outcome SimulateParams(const Params& p, double loss_window, Simulator& simulator,
                       const std::vector<double>& envelope_times,
                       const std::function<void(const TrajectoryRow&)>* tap, SimResult* result_out,
                       Differentiation* differentiate, const requirements::StudyRequirements* requirements) {
  // One recorder per thread, its buffers kept from run to run.
  thread_local requirements::SignalRecorder recorder;
  PendingRun run;
  if (!Prepare(run, p, loss_window, envelope_times, tap, requirements, recorder)) return run.out;
  try {
    SimResult result;
    if (differentiate) {
      result = simulator.Differentiate(p, differentiate->options, *differentiate->out, run.observer, {},
                                       run.noise_ptr());
    } else {
      result = simulator.Run(p, run.observer, run.noise_ptr());
    }
    Conclude(run, result, result_out);
  } catch (const std::exception& e) {
    Errored(run, e, requirements);
  }
  return run.out;
}

std::vector<Outcome> SimulateParamsBatch(const std::vector<ParamsRun>& params, Simulator& simulator,
                                         const std::vector<double>& envelope_times, int lanes) {
  // One recorder per run of the batch (they run together), kept by the thread from batch to batch.
  thread_local std::vector<std::unique_ptr<requirements::SignalRecorder>> recorders;
  while (recorders.size() < params.size()) recorders.push_back(std::make_unique<requirements::SignalRecorder>());
  std::vector<PendingRun> runs(params.size());
  std::vector<BatchItem> items;
  std::vector<size_t> of_item;
  items.reserve(params.size());
  for (size_t i = 0; i < params.size(); ++i) {
    const ParamsRun& r = params[i];
    if (!Prepare(runs[i], r.params, r.loss_window, envelope_times, nullptr, r.requirements, *recorders[i])) continue;
    BatchItem item;
    item.params = &r.params;
    item.observer = runs[i].observer;
    item.noise = runs[i].noise_ptr();
    items.push_back(std::move(item));
    of_item.push_back(i);
  }
  simulator.RunBatch(items, lanes);
  std::vector<Outcome> out(params.size());
  for (size_t k = 0; k < items.size(); ++k) {
    PendingRun& run = runs[of_item[k]];
    try {
      if (items[k].error) std::rethrow_exception(items[k].error);
      Conclude(run, items[k].result, nullptr);
    } catch (const std::exception& e) {
      Errored(run, e, params[of_item[k]].requirements);
    }
  }
  for (size_t i = 0; i < params.size(); ++i) out[i] = std::move(runs[i].out);
  return out;
}

RunRecord SimulateSample(const Study& study, const Sampler& sampler, std::uint64_t run, Simulator& simulator,
                         const std::vector<double>& envelope_times, const RowTap* tap, std::vector<SimResult>* results,
                         Differentiation* differentiate) {
  RunRecord record;
  if (results) results->assign(study.mc.controllers.size(), SimResult());
  std::optional<Params> sample = StartRecord(study, sampler, run, envelope_times, record);
  if (!sample) return record;
  for (size_t c = 0; c < study.mc.controllers.size(); ++c) {
    const std::function<void(const TrajectoryRow&)> row_tap = [tap, c](const TrajectoryRow& row) { (*tap)(c, row); };
    record.outcomes[c] =
        SimulateParams(WithController(*sample, study.mc.controllers[c]), study.mc.loss_window, simulator,
                       envelope_times, tap ? &row_tap : nullptr, results ? &(*results)[c] : nullptr, differentiate,
                       &study.requirements);
  }
  return record;
}

std::vector<RunRecord> SimulateSamples(const std::vector<StudySample>& samples, Simulator& simulator,
                                       const std::vector<double>& envelope_times, int lanes) {
  std::vector<RunRecord> records(samples.size());
  std::vector<ParamsRun> params;
  std::vector<std::pair<size_t, size_t>> slots;  // (record, controller) of each parameter set
  for (size_t i = 0; i < samples.size(); ++i) {
    const Study& study = *samples[i].study;
    const std::optional<Params> sample = StartRecord(study, *samples[i].sampler, samples[i].run, envelope_times, records[i]);
    if (!sample) continue;
    for (size_t c = 0; c < study.mc.controllers.size(); ++c) {
      params.push_back({WithController(*sample, study.mc.controllers[c]), study.mc.loss_window, &study.requirements});
      slots.emplace_back(i, c);
    }
  }
  std::vector<Outcome> outcomes = SimulateParamsBatch(params, simulator, envelope_times, lanes);
  for (size_t k = 0; k < slots.size(); ++k) records[slots[k].first].outcomes[slots[k].second] = std::move(outcomes[k]);
  return records;
}

size_t SamplesPerItem(int lanes, size_t runs, size_t threads) {
  if (lanes <= 1) return 1;
  const size_t per_thread = runs / (4 * std::max<size_t>(1, threads));
  return std::clamp(per_thread, static_cast<size_t>(lanes), static_cast<size_t>(8 * lanes));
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
