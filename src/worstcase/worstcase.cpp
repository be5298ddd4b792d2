#include "worstcase/worstcase.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nlopt.hpp>

#include "base/errors.hpp"
#include "base/number.hpp"
#include "model/options.hpp"
#include "sim/simulator.hpp"

namespace tra::worstcase {
namespace {

using W = WorstcaseOptions;
using montecarlo::Distribution;

config::OptionTable<W> MakeTable() {
  using config::Bounds;
  using config::Field;
  using config::Integer;
  config::Option<W> metric = config::Text<W>("worstcase.metric", "-",
                                             "the metric maximised (any column of runs.csv from rmse_deg to mass_events)",
                                             Field(&W::metric));
  metric.check = [](const W& w) {
    if (montecarlo::FindMetric(w.metric) < 0)
      throw config::InvalidOption("worstcase.metric", "worstcase.metric must name a metric, is '" + w.metric + "'");
  };
  config::Option<W> threads = Integer<W, int>("worstcase.threads", "-",
                                              "controllers searched at a time; 0 = every hardware thread; results do "
                                              "not depend on it",
                                              Field(&W::threads), Bounds::Closed(0, 4096));
  threads.in_ini = [](const W&) { return false; };
  return config::OptionTable<W>({
      metric,
      config::Real<W>("worstcase.sigma_bound", "-",
                      "normal and lognormal inputs are searched within mean -+ k sigma (of ln X for lognormal); "
                      "uniform and truncnormal inputs over their support",
                      Field(&W::sigma_bound), Bounds::Positive().AtMost(8)),
      Integer<W, int>("worstcase.global_evals", "-", "evaluations of the global search (NLopt GN_DIRECT_L)",
                      Field(&W::global_evals), Bounds::Closed(10, 1000000)),
      Integer<W, int>("worstcase.local_evals", "-", "evaluations of the local polish (NLopt LN_BOBYQA); 0 = none",
                      Field(&W::local_evals), Bounds::Closed(0, 1000000)),
      Integer<W, std::uint64_t>("worstcase.samples", "-",
                                "Monte Carlo samples of the study run for comparison when no --compare is given",
                                Field(&W::samples), Bounds::Closed(0, 1e9)),
      threads,
  });
}

double MetricOf(const montecarlo::Outcome& out, int metric) {
  return out.ok() ? out.metrics[static_cast<size_t>(metric)] : std::numeric_limits<double>::quiet_NaN();
}

// The state of one search: the study, the box, and what has been evaluated.
struct Context {
  const montecarlo::Study* study = nullptr;
  const Box* box = nullptr;
  int metric = 0;
  ControllerType controller = ControllerType::kPid;
  Simulator simulator;
  Search* search = nullptr;
  std::string phase;
};

// A run that did not complete: below every value of a metric (all are >= 0).
constexpr double kNoValue = -1e30;

// NLopt's objective (maximised), on t in [0, 1]^k: the metric at lo + t (hi - lo).
double Objective(unsigned n, const double* t, double* /*grad*/, void* data) {
  auto& c = *static_cast<Context*>(data);
  Evaluation e;
  e.index = static_cast<long>(c.search->history.size());
  e.phase = c.phase;
  for (unsigned j = 0; j < n; ++j) e.inputs.push_back(c.box->lo[j] + t[j] * (c.box->hi[j] - c.box->lo[j]));
  montecarlo::Outcome out;
  try {
    out = montecarlo::SimulateParams(ParamsAt(*c.study, e.inputs, c.controller), c.simulator, {});
  } catch (const std::invalid_argument& ex) {
    out.status = Status::kInvalidParameters;
  }
  e.status = out.status;
  e.value = MetricOf(out, c.metric);
  const bool usable = out.ok() && std::isfinite(e.value);
  if (usable && (c.search->worst_inputs.empty() || e.value > c.search->worst_value)) {
    c.search->worst_value = e.value;
    c.search->worst_inputs = e.inputs;
  }
  c.search->history.push_back(e);
  return usable ? e.value : kNoValue;
}

// One NLopt phase from t (updated to its best point); returns its stop reason.
std::string RunPhase(const char* algorithm, int evals, Context& context, std::vector<double>& t) {
  const unsigned n = static_cast<unsigned>(t.size());
  nlopt::opt opt(algorithm, n);
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_max_objective(Objective, &context);
  opt.set_maxeval(evals);
  opt.set_xtol_abs(1e-6);
  double f = 0;
  std::string reason;
  try {
    opt.optimize(t, f);
    const char* name = nlopt_result_to_string(static_cast<nlopt_result>(opt.last_optimize_result()));
    reason = name ? name : "?";
  } catch (const std::exception& e) {
    reason = std::string("stopped: ") + e.what();
  }
  return std::string(algorithm) + " " + reason;
}

}  // namespace

const config::OptionTable<WorstcaseOptions>& WorstcaseTable() {
  static const config::OptionTable<WorstcaseOptions> table = MakeTable();
  return table;
}

void WorstcaseOptions::Validate() const { WorstcaseTable().Check(*this); }

Box MakeBox(const montecarlo::Study& study, double k) {
  Box box;
  for (const auto& input : study.inputs) {
    const Distribution& d = input.distribution;
    if (d.is_choice())
      throw UsageError("tra worstcase: uncertain." + input.option + " = " + d.ToString() +
                       " is a choice; the worst-case search needs real-valued inputs");
    const auto& p = d.parameters();
    const std::string text = d.ToString();
    double lo, hi;
    std::string why = "support";
    if (text.rfind("uniform", 0) == 0) {
      lo = p[0], hi = p[1];
    } else if (text.rfind("truncnormal", 0) == 0) {
      lo = p[2], hi = p[3];
    } else if (text.rfind("lognormal", 0) == 0) {
      lo = std::exp(p[0] - k * p[1]), hi = std::exp(p[0] + k * p[1]);
      why = "exp(mu -+ " + FormatDouble(k) + " sigma)";
    } else {
      lo = p[0] - k * p[1], hi = p[0] + k * p[1];
      why = "mu -+ " + FormatDouble(k) + " sigma";
    }
    box.lo.push_back(lo);
    box.hi.push_back(hi);
    box.why.push_back(why);
  }
  return box;
}

Params ParamsAt(const montecarlo::Study& study, const std::vector<double>& inputs, ControllerType controller) {
  Params p = study.base;
  for (size_t j = 0; j < study.inputs.size(); ++j) SetOption(p, study.inputs[j].option, FormatDouble(inputs[j]));
  return montecarlo::WithController(p, controller);
}

Search FindWorstCase(const montecarlo::Study& study, const WorstcaseOptions& options, const Box& box,
                     ControllerType controller) {
  Search search;
  search.controller = controller;
  Context context;
  context.study = &study;
  context.box = &box;
  context.metric = montecarlo::FindMetric(options.metric);
  context.controller = controller;
  context.search = &search;
  context.phase = "global";
  search.nominal_value =
      MetricOf(montecarlo::SimulateParams(montecarlo::WithController(study.base, controller), context.simulator, {}),
               context.metric);
  std::vector<double> t(box.lo.size(), 0.5);
  search.stop = RunPhase("GN_DIRECT_L", options.global_evals, context, t);
  if (options.local_evals > 0 && !search.worst_inputs.empty()) {
    for (size_t j = 0; j < t.size(); ++j)
      t[j] = box.hi[j] > box.lo[j] ? (search.worst_inputs[j] - box.lo[j]) / (box.hi[j] - box.lo[j]) : 0.5;
    context.phase = "local";
    search.stop += "; " + RunPhase("LN_BOBYQA", options.local_evals, context, t);
  }
  return search;
}

std::string HistoryCsv(const montecarlo::Study& study, const WorstcaseOptions& options,
                       const std::vector<Search>& searches) {
  std::string s = "eval,controller,phase";
  for (const auto& input : study.inputs) s += "," + input.option;
  s += ",status," + options.metric + "\n";
  for (const Search& search : searches)
    for (const Evaluation& e : search.history) {
      s += std::to_string(e.index) + "," + ControllerName(search.controller) + "," + e.phase;
      for (double v : e.inputs) s += "," + FormatDouble(v);
      s += "," + std::string(StatusName(e.status)) + "," + (std::isfinite(e.value) ? FormatDouble(e.value) : "") + "\n";
    }
  return s;
}

}  // namespace tra::worstcase
