#include "worstcase/worstcase.hpp"

#include <cmath>
#include <limits>

#include "base/errors.hpp"
#include "base/format.hpp"
#include "base/number.hpp"
#include "base/parallel.hpp"
#include "base/stop_signal.hpp"
#include "io/study_requirements.hpp"
#include "model/options.hpp"
#include "sim/simulator.hpp"

namespace tra::worstcase {
namespace {

using W = WorstcaseOptions;
using S = SearchOptions;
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
  config::Option<W> requirement = config::Text<W>(
      "worstcase.requirement", "-",
      "a requirement of the study's [requirements] whose robustness rho is minimised instead of the metric "
      "(falsification; a run that does not complete counts as rho = -inf)",
      Field(&W::requirement));
  requirement.in_json = [](const W& w) { return !w.requirement.empty(); };
  requirement.in_ini = requirement.in_json;
  config::Option<W> stop = config::Switch<W>(
      "worstcase.stop_at_violation",
      "with worstcase.requirement: stop at the first evaluation with rho < 0 (in the order of the history)",
      Field(&W::stop_at_violation));
  stop.in_json = [](const W& w) { return !w.requirement.empty(); };
  stop.in_ini = stop.in_json;
  stop.check = [](const W& w) {
    if (w.stop_at_violation && w.requirement.empty())
      throw config::InvalidOption("worstcase.stop_at_violation",
                                  "worstcase.stop_at_violation = true needs worstcase.requirement (a requirement "
                                  "whose violation stops the search)");
  };
  config::Option<W> threads = Integer<W, int>("worstcase.threads", "-",
                                              "simulations at a time; 0 = every hardware thread; results do not "
                                              "depend on it",
                                              Field(&W::search, &S::threads), Bounds::Closed(0, 4096));
  threads.in_ini = [](const W&) { return false; };
  return config::OptionTable<W>({
      metric,
      requirement,
      stop,
      config::Real<W>("worstcase.sigma_bound", "-",
                      "normal and lognormal inputs are searched within mean -+ k sigma (of ln X for lognormal); "
                      "uniform and truncnormal inputs over their support",
                      Field(&W::sigma_bound), Bounds::Positive().AtMost(8)),
      Integer<W, int>("worstcase.max_vertices", "-",
                      "the design evaluates every vertex of the box when there are at most this many (2^d for d "
                      "inputs); 0 = none",
                      Field(&W::search, &S::max_vertices), Bounds::Closed(0, 1 << 20)),
      Integer<W, int>("worstcase.design_points", "-",
                      "space-filling points of the design (digitally shifted Sobol points)",
                      Field(&W::search, &S::design_points), Bounds::Closed(0, 1000000)),
      Integer<W, int>("worstcase.global_evals", "-",
                      "evaluations of the global search after the design (NLopt GN_DIRECT_L); 0 = none",
                      Field(&W::search, &S::global_evals), Bounds::Closed(0, 1000000)),
      Integer<W, int>("worstcase.polishes", "-",
                      "local polishes from the best points found that are at least worstcase.distinct_distance "
                      "apart; 0 = none",
                      Field(&W::search, &S::polishes), Bounds::Closed(0, 1000)),
      Integer<W, int>("worstcase.local_evals", "-", "evaluations of each local polish (NLopt LN_BOBYQA); 0 = none",
                      Field(&W::search, &S::local_evals), Bounds::Closed(0, 1000000)),
      config::Real<W>("worstcase.distinct_distance", "-",
                      "two points are distinct when their normalised distance (Euclidean, on the box scaled to the "
                      "unit cube, divided by sqrt(d)) is at least this; also the radius within which the polishes' "
                      "end points count as one local maximum",
                      Field(&W::search, &S::distinct_distance), Bounds::Positive().AtMost(1)),
      Integer<W, int>("worstcase.check_points", "-",
                      "space-filling points evaluated after the search (a Latin hypercube independent of the "
                      "design) to check that none is worse; 0 = no check",
                      Field(&W::search, &S::check_points), Bounds::Closed(0, 1000000)),
      Integer<W, std::uint64_t>("worstcase.seed", "-", "keys the design's Sobol shift and the check's Latin hypercube",
                                Field(&W::search, &S::seed)),
      Integer<W, std::uint64_t>("worstcase.samples", "-",
                                "Monte Carlo samples of the study run for comparison when no --compare is given",
                                Field(&W::samples), Bounds::Closed(0, 1e9)),
      threads,
  });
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
      throw UsageError("uncertain." + input.option + " = " + d.ToString() +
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
    if (!std::isfinite(lo) || !std::isfinite(hi) || !std::isfinite(hi - lo))
      throw UsageError("uncertain." + input.option + " = " + text + " gives the box [" +
                       General(lo, 6) + ", " + General(hi, 6) + "] (" + why +
                       "), whose bounds or width are not finite numbers");
    box.lo.push_back(lo);
    box.hi.push_back(hi);
    box.why.push_back(why);
  }
  return box;
}

std::string BoxText(const montecarlo::Study& study, const Box& box) {
  std::string s;
  for (size_t j = 0; j < study.inputs.size(); ++j)
    s += (j ? ", " : "") + study.inputs[j].option + " in [" + General(box.lo[j], 6) + ", " + General(box.hi[j], 6) +
         "] (" + box.why[j] + ")";
  return s;
}

Params ParamsAt(const montecarlo::Study& study, const std::vector<double>& inputs, ControllerType controller) {
  Params p = study.base;
  for (size_t j = 0; j < study.inputs.size(); ++j) SetOption(p, study.inputs[j].option, FormatDouble(inputs[j]));
  return montecarlo::WithController(p, controller);
}

int FindRequirement(const montecarlo::Study& study, const WorstcaseOptions& options) {
  if (options.requirement.empty()) return -1;
  return static_cast<int>(
      requirements::Find(study.requirements, "worstcase.requirement = " + options.requirement, options.requirement));
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A requirement search's rho of a run: the requirement's rho, -inf when the run did not complete.
double RhoOf(const montecarlo::Outcome& out) { return out.ok() ? out.robustness.at(0) : -kInf; }

// The least reported rho of the history (the first of equals); the search's value and inputs.
void TakeLeastRho(Search& search) {
  for (const Evaluation& e : search.found.history)
    if (search.index < 0 || e.reported < search.value) {
      search.value = e.reported;
      search.inputs = e.inputs;
      search.index = e.index;
    }
}

}  // namespace

Search FindWorstCase(const montecarlo::Study& study, const WorstcaseOptions& options, const Box& box,
                     ControllerType controller, const SearchProgress& progress) {
  Search search;
  search.controller = controller;
  const int metric = montecarlo::FindMetric(options.metric);
  const int r = FindRequirement(study, options);
  search.falsification = r >= 0;
  // A requirement search evaluates that requirement alone on every run.
  requirements::StudyRequirements searched;
  if (r >= 0) searched.push_back(study.requirements[static_cast<size_t>(r)]);
  const requirements::StudyRequirements* reqs = r >= 0 ? &searched : nullptr;
  std::vector<Simulator> simulators(static_cast<size_t>(ResolveThreads(options.search.threads)));
  const montecarlo::Outcome nominal =
      montecarlo::SimulateParams(montecarlo::WithController(study.base, controller), study.mc.loss_window,
                                 simulators[0], {}, nullptr, nullptr, nullptr, reqs);
  search.nominal_value = r >= 0        ? RhoOf(nominal)
                         : nominal.ok() ? nominal.metrics[static_cast<size_t>(metric)]
                                        : std::numeric_limits<double>::quiet_NaN();
  const Objective objective = [&](const std::vector<double>& inputs, int worker) {
    Sample s;
    // Stop requested (SIGINT, SIGTERM): the remaining evaluations are answered
    // without a simulation, so the search ends at once; its result is discarded.
    if (StopSignals::Caught()) {
      s.message = "the search was interrupted";
      return s;
    }
    montecarlo::Outcome out;
    try {
      out = montecarlo::SimulateParams(ParamsAt(study, inputs, controller), study.mc.loss_window,
                                       simulators[static_cast<size_t>(worker)], {}, nullptr, nullptr, nullptr, reqs);
    } catch (const std::invalid_argument& e) {
      out.status = Status::kInvalidParameters;
      out.message = e.what();
    }
    s.status = out.status;
    s.message = out.message;
    if (r >= 0) {
      s.reported = RhoOf(out);
      if (out.ok()) s.value = -s.reported;  // an infinite rho is no value the search can use; it is reported
      s.stop = options.stop_at_violation && s.reported < 0;
    } else if (out.ok()) {
      s.value = out.metrics[static_cast<size_t>(metric)];
    }
    return s;
  };
  search.found = Maximise(objective, box, options.search, progress);
  if (r >= 0) {
    TakeLeastRho(search);
  } else {
    search.value = search.found.value;
    search.inputs = search.found.inputs;
    search.index = search.found.index;
  }
  const Evidence& e = search.found.evidence;
  if (!search.found.found() && !search.found.stopped() && !StopSignals::Caught())
    throw UsageError("no run over the box of the uncertain inputs completes for controller " +
                     std::string(ControllerName(controller)) + ": none of the " + std::to_string(e.evaluations) +
                     " points of the design (the box's centre, " + std::to_string(e.vertices) + " vertices and " +
                     std::to_string(e.design_points) + " space-filling points) gives a value of " +
                     (r >= 0 ? "rho_" + options.requirement + " (a finite rho)" : options.metric) +
                     " (the first: " + search.found.first_refusal + "). The box: " + BoxText(study, box));
  return search;
}

std::string HistoryCsv(const montecarlo::Study& study, const WorstcaseOptions& options,
                       const std::vector<Search>& searches) {
  std::string s = "eval,controller,phase,polish";
  for (const auto& input : study.inputs) s += "," + input.option;
  const int r = FindRequirement(study, options);
  s += ",status," + (r >= 0 ? "rho_" + options.requirement : options.metric) + "\n";
  for (const Search& search : searches)
    for (const Evaluation& e : search.found.history) {
      s += std::to_string(e.index) + "," + ControllerName(search.controller) + "," + PhaseName(e.phase) + "," +
           (e.polish >= 0 ? std::to_string(e.polish) : "");
      for (double v : e.inputs) s += "," + FormatDouble(v);
      s += "," + std::string(StatusName(e.status)) + "," +
           (r < 0 ? ExactCell(e.value) : std::isinf(e.reported) ? (e.reported > 0 ? "inf" : "-inf") : ExactCell(e.reported)) +
           "\n";
    }
  return s;
}

}  // namespace tra::worstcase
