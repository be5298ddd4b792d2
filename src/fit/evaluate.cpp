#include "fit/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "base/errors.hpp"
#include "base/parallel.hpp"
#include "base/stop_signal.hpp"
#include "base/text.hpp"
#include "model/params_of.hpp"
#include "model/plant.hpp"
#include "sim/gradient_check.hpp"

namespace tra::fit {

SimulatorPool::Lease::~Lease() {
  std::lock_guard<std::mutex> lock(pool_.mutex_);
  pool_.free_.push_back(std::move(simulator_));
}

SimulatorPool::Lease SimulatorPool::Take() {
  std::unique_ptr<Simulator> s;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!free_.empty()) {
      s = std::move(free_.back());
      free_.pop_back();
    }
  }
  if (!s) s = std::make_unique<Simulator>();
  return Lease(*this, std::move(s));
}

namespace {

// A stop request (SIGINT, SIGTERM, while StopSignals is installed) ends the fit
// at its next evaluation; nothing of it is written.
void ThrowIfStopped() {
  if (const int signal = StopSignals::Caught())
    throw Interrupted(signal, "interrupted by signal " + std::to_string(signal) + " before the fit finished: nothing written");
}


// max |phi - phi_d| over t >= t0, in % of the reference's scale: the
// cosine's amplitude, or the step |phi_d - phi(0)| of a constant reference.
class PeakTracker {
 public:
  PeakTracker(const Params& p, double t0) : t0_(t0) {
    const ReferenceValue r0 = EvaluateReference(p.reference, 0.0);
    scale_ = p.reference.type == ReferenceType::kCosine ? std::fabs(DegToRad(p.reference.amplitude_deg))
                                                        : std::fabs(r0.phi_d - DegToRad(p.sim.phi0_deg));
  }
  void Add(const TrajectoryRow& row) {
    if (row.t >= t0_ - 1e-12) peak_ = std::fmax(peak_, std::fabs(row.phi - row.phi_ref));
  }
  double Percent() const { return scale_ > 0 ? 100.0 * peak_ / scale_ : NAN; }

 private:
  double t0_, scale_ = 0, peak_ = 0;
};

}  // namespace

double TargetMetric(const Metrics& m, double peak_error_pct, const std::string& name) {
  if (name == "rmse_rad") return m.rmse_rad;
  if (name == "rmse_deg") return m.rmse_deg;
  if (name == "effort") return m.effort;
  if (name == "tv_u") return m.tv_u;
  if (name == "max_abs_u") return m.max_abs_u;
  if (name == "saturated_fraction") return m.saturated_fraction;
  if (name == "overshoot_pct") return m.overshoot_pct.value_or(NAN);
  if (name == "settling_time") return m.settling_time.value_or(NAN);
  if (name == "peak_error_pct") return peak_error_pct;
  throw std::logic_error("TargetMetric: unknown metric " + name);
}

std::vector<double> ObservedValues(const Problem& problem) {
  std::vector<double> out;
  if (problem.data) {
    const DataSet& d = *problem.data;
    for (size_t i = 0; i < d.t.size(); ++i)
      for (const DataColumn& c : d.columns)
        if (!std::isnan(c.values[i])) out.push_back(c.values[i]);
  }
  for (const Target& t : problem.targets) out.push_back(t.value);
  return out;
}

std::vector<double> ResidualSigmas(const Problem& problem) {
  std::vector<double> out;
  if (problem.data) {
    const DataSet& d = *problem.data;
    for (size_t i = 0; i < d.t.size(); ++i)
      for (size_t c = 0; c < d.columns.size(); ++c)
        if (!std::isnan(d.columns[c].values[i])) out.push_back(problem.column_sigma[c]);
  }
  for (const Target& t : problem.targets) out.push_back(t.sigma);
  return out;
}

struct Evaluator::RunOutput {
  bool ok = false;
  std::string message;
  Metrics metrics;
  double peak_error_pct = NAN;
  std::vector<double> data_values;  // DataSampler::values()
};

Evaluator::Evaluator(const Problem& problem, Assignment assignment, SimulatorPool& pool)
    : problem_(problem), assignment_(std::move(assignment)), pool_(pool), observed_(ObservedValues(problem)),
      sigmas_(ResidualSigmas(problem)) {}

void Evaluator::RunOne(size_t run, const std::vector<double>& x, RunOutput& out) const {
  Params p;
  try {
    p = problem_.RunParams(run, assignment_, x);
  } catch (const std::invalid_argument& e) {
    out.message = problem_.runs[run].name + ": " + e.what();
    return;
  }
  const RunModel& model = problem_.runs[run];
  PeakTracker peak(p, problem_.peak_after);
  std::optional<DataSampler> sampler;
  if (model.compare_data) sampler.emplace(*problem_.data, p.GridStep(), !p.continuous());
  SimulatorPool::Lease simulator = pool_.Take();
  const SimResult result = (*simulator).Run(
      p,
      [&](const TrajectoryRow& row) {
        peak.Add(row);
        if (sampler) (*sampler)(row);
      },
      model.noise.get());
  if (!result.ok()) {
    out.message = model.name + ": " + StatusName(result.status) + ": " + result.message;
    return;
  }
  if (sampler && !sampler->complete()) {
    out.message = model.name + ": the simulation ends before the data's last time";
    return;
  }
  out.ok = true;
  out.metrics = result.metrics;
  out.peak_error_pct = peak.Percent();
  if (sampler) out.data_values = sampler->values();
}

Evaluation Evaluator::Evaluate(const std::vector<double>& x, int threads) const {
  ThrowIfStopped();
  std::vector<RunOutput> outputs(problem_.runs.size());
  ParallelFor(static_cast<long>(outputs.size()), threads,
              [&](long r, int) { RunOne(static_cast<size_t>(r), x, outputs[static_cast<size_t>(r)]); });
  Evaluation e;
  for (const RunOutput& o : outputs) {
    if (o.ok) continue;
    e.message = o.message;
    return e;
  }
  for (size_t r = 0; r < outputs.size(); ++r) {
    if (!problem_.runs[r].compare_data) continue;
    const std::vector<double>& v = outputs[r].data_values;
    const DataSet& d = *problem_.data;
    for (size_t i = 0; i < d.t.size(); ++i)
      for (size_t c = 0; c < d.columns.size(); ++c)
        if (!std::isnan(d.columns[c].values[i])) e.simulated.push_back(v[i * d.columns.size() + c]);
  }
  for (const Target& t : problem_.targets) {
    const RunOutput& o = outputs[t.run];
    const double v = TargetMetric(o.metrics, o.peak_error_pct, t.metric);
    if (!std::isfinite(v)) {
      e.message = t.key + " is not defined for this run";
      e.simulated.clear();
      return e;
    }
    e.simulated.push_back(v);
  }
  e.residuals.resize(e.simulated.size());
  e.cost = 0;
  e.signal = 0;
  for (size_t i = 0; i < e.simulated.size(); ++i) {
    e.residuals[i] = (e.simulated[i] - observed_[i]) / sigmas_[i];
    e.cost += e.residuals[i] * e.residuals[i];
    e.signal += (e.simulated[i] / sigmas_[i]) * (e.simulated[i] / sigmas_[i]);
  }
  e.ok = std::isfinite(e.cost);
  if (!e.ok) e.message = "the cost is not finite";
  return e;
}

namespace {

// The field of trajectory column `name` among the columns with derivatives (kTangentColumnNames), or -1.
int TangentColumn(const std::string& name) {
  for (int c = 0; c < kTangentColumns; ++c)
    if (name == kTangentColumnNames[c]) return c;
  return -1;
}

}  // namespace

ResidualDerivatives Evaluator::Differentiate(const std::vector<double>& x) const {
  ThrowIfStopped();
  ResidualDerivatives out;
  const std::vector<Parameter>& parameters = problem_.parameters;
  const size_t p = parameters.size();
  // The options the parameters drive, each once, and which of them each parameter sets.
  std::vector<std::string> options;
  std::vector<std::vector<size_t>> of(p);
  for (size_t j = 0; j < p; ++j)
    for (const std::string& o : parameters[j].options) {
      size_t k = std::find(options.begin(), options.end(), o) - options.begin();
      if (k == options.size()) options.push_back(o);
      of[j].push_back(k);
    }
  const std::vector<std::string>& differentiable = DifferentiableOptions();
  for (const std::string& o : options)
    if (std::find(differentiable.begin(), differentiable.end(), o) == differentiable.end()) {
      out.why = o + " has no derivatives (those that have: " + Join(differentiable, ", ") + ")";
      return out;
    }
  if (options.size() > static_cast<size_t>(kMaxSensitivityOptions)) {
    out.why = std::to_string(options.size()) + " fitted options, more than the " +
              std::to_string(kMaxSensitivityOptions) + " a run can be differentiated by";
    return out;
  }
  if (problem_.data)
    for (const DataColumn& c : problem_.data->columns) {
      if (TangentColumn(c.column->name) < 0) {
        out.why = std::string("data column ") + c.column->name + " has no derivatives (those that have: " +
                  Join(std::vector<std::string>(kTangentColumnNames, kTangentColumnNames + kTangentColumns), ", ") + ")";
        return out;
      }
    }
  const std::vector<std::string>& metrics = DifferentiableMetrics();
  for (const Target& t : problem_.targets)
    if (std::find(metrics.begin(), metrics.end(), t.metric) == metrics.end()) {
      out.why = "target " + t.key + ": " + t.metric + " has no derivatives (those that have: " + Join(metrics, ", ") + ")";
      return out;
    }

  // d value / d option per run: the data values (DataSampler over rows of derivatives) and the metrics.
  const size_t n_options = options.size();
  std::vector<std::vector<std::vector<double>>> data_d(problem_.runs.size());  // [run][option][value]
  std::vector<Sensitivity> sens(problem_.runs.size());
  for (size_t r = 0; r < problem_.runs.size(); ++r) {
    const RunModel& model = problem_.runs[r];
    Params prm;
    try {
      prm = problem_.RunParams(r, assignment_, x);
      ParseSensitivityOptions(Join(options, ","), prm);
    } catch (const std::invalid_argument& e) {
      out.why = model.name + ": " + e.what();
      return out;
    }
    std::vector<DataSampler> samplers;
    if (model.compare_data)
      for (size_t o = 0; o < n_options; ++o) samplers.emplace_back(*problem_.data, prm.GridStep(), !prm.continuous());
    SimulatorPool::Lease simulator = pool_.Take();
    const SimResult result = (*simulator).Differentiate(
        prm, options, sens[r], {},
        [&](double t, const double* d, bool) {
          for (size_t o = 0; o < samplers.size(); ++o) {
            TrajectoryRow row;
            row.t = t;
            const double* c = d + o * kTangentColumns;
            row.phi = c[0], row.phi_dot = c[1], row.l_m = c[2], row.l_m_dot = c[3];
            row.u_cmd = c[4], row.u = c[5], row.s = c[6], row.f_hat = c[7];
            samplers[o](row);
          }
        },
        model.noise.get());
    ++out.simulations;
    if (!result.ok()) {
      out.why = model.name + ": " + StatusName(result.status) + ": " + result.message;
      return out;
    }
    if (sens[r].obstruction.found()) {
      out.why = model.name + ": " + sens[r].Status();
      out.obstruction = true;
      return out;
    }
    for (const DataSampler& s : samplers) {
      if (!s.complete()) {
        out.why = model.name + ": the simulation ends before the data's last time";
        return out;
      }
      data_d[r].push_back(s.values());
    }
  }

  // Row i of the Jacobian: d simulated_i / d x_j = sum over the options of parameter j, over sigma_i.
  const size_t n = sigmas_.size();
  out.jacobian.assign(n * p, 0.0);
  size_t i = 0;
  auto add = [&](const std::vector<double>& d_option) {  // d simulated_i / d option, per option
    for (size_t j = 0; j < p; ++j) {
      double sum = 0;
      for (size_t k : of[j]) sum += d_option[k];
      out.jacobian[i * p + j] = sum / sigmas_[i];
    }
    ++i;
  };
  for (size_t r = 0; r < problem_.runs.size(); ++r) {
    if (!problem_.runs[r].compare_data) continue;
    const DataSet& d = *problem_.data;
    const size_t columns = d.columns.size();
    for (size_t row = 0; row < d.t.size(); ++row)
      for (size_t c = 0; c < columns; ++c) {
        if (std::isnan(d.columns[c].values[row])) continue;
        std::vector<double> d_option(n_options);
        for (size_t o = 0; o < n_options; ++o) d_option[o] = data_d[r][o][row * columns + c];
        add(d_option);
      }
  }
  for (const Target& t : problem_.targets) {
    const Sensitivity& s = sens[t.run];
    const auto it = s.gradient.find(t.metric);
    if (it == s.gradient.end()) {
      const auto why = s.metric_status.find(t.metric);
      out.why = "target " + t.key + ": " + (why != s.metric_status.end() ? why->second : "no derivative");
      out.obstruction = true;
      out.jacobian.clear();
      return out;
    }
    add(it->second);
  }
  for (double v : out.jacobian)
    if (!std::isfinite(v)) {
      out.why = "a derivative is not finite";
      out.jacobian.clear();
      return out;
    }
  out.ok = i == n;
  if (!out.ok) out.why = "the derivatives do not match the residuals";
  return out;
}

std::vector<TrajectoryRow> Evaluator::Trajectory(size_t run, const std::vector<double>& x) const {
  const Params p = problem_.RunParams(run, assignment_, x);
  std::vector<TrajectoryRow> rows;
  SimulatorPool::Lease simulator = pool_.Take();
  (*simulator).Run(p, [&rows](const TrajectoryRow& row) { rows.push_back(row); }, problem_.runs[run].noise.get());
  return rows;
}

}  // namespace tra::fit
