#include "fit/coverage.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <ostream>

#include "base/errors.hpp"
#include "base/format.hpp"
#include "base/normal_stream.hpp"
#include "base/number.hpp"
#include "base/parallel.hpp"
#include "fit/run.hpp"
#include "model/options.hpp"
#include "sim/simulator.hpp"

namespace tra::fit {
namespace {

// The fitted parameters: options and the box.
struct Fitted {
  std::vector<std::string> options;
  double lower, upper;
};

const std::vector<Fitted>& FittedParameters() {
  static const std::vector<Fitted> fitted = {
      {{"mass.J_m"}, 0.8, 2.5},
      {{"mass.mu_k", "mass.mu_s"}, 0.02, 0.2},
      {{"mass.l_init"}, -0.3, 0.1},
  };
  return fitted;
}

constexpr double kSigmaPhi = 0.002;  // rad
constexpr double kSigmaLm = 0.002;   // m
constexpr long kEvery = 10;          // data every 10th sample: 10 ms

// The draws of a repetition, in the header's order.
struct Draws {
  std::vector<double> truth, start;
};

Draws DrawRepetition(NormalStream& stream) {
  Draws d;
  for (const Fitted& f : FittedParameters()) d.truth.push_back(f.lower + stream.Uniform() * (f.upper - f.lower));
  for (size_t j = 0; j < FittedParameters().size(); ++j) {
    const Fitted& f = FittedParameters()[j];
    const double sign = stream.Uniform() < 0.5 ? -1.0 : 1.0;
    d.start.push_back(std::clamp(d.truth[j] * (1.0 + sign * kCoverageStartOffset), f.lower, f.upper));
  }
  return d;
}

}  // namespace

bool CoverageResult::Pass() const {
  const double n = static_cast<double>(settings.repetitions);
  for (const CoverageParameter& p : parameters)
    if (static_cast<double>(p.covered) < kCoverageRequired * n) return false;
  return !parameters.empty();
}

double CoverageResult::LongestFit() const {
  double longest = 0;
  for (const CoverageRepetition& r : repetitions) longest = std::max(longest, r.fit_wall_s);
  return longest;
}

std::vector<double> DrawTruth(long repetition) {
  NormalStream stream(kCoverageSeed + static_cast<std::uint64_t>(repetition));
  return DrawRepetition(stream).truth;
}

Params SyntheticTruth(const CoverageSettings& settings, const std::vector<double>& truth) {
  Params p;
  SetOption(p, "controller.type", "pid");
  SetOption(p, "sim.method", "dopri5");
  p.sim.t_end = settings.t_end;
  for (size_t j = 0; j < FittedParameters().size(); ++j)
    for (const std::string& option : FittedParameters()[j].options) SetOption(p, option, FormatDouble(truth[j]));
  p.Validate();
  return p;
}

Problem SyntheticProblem(const CoverageSettings& settings, long repetition, const std::vector<TrajectoryRow>& truth_rows) {
  NormalStream stream(kCoverageSeed + static_cast<std::uint64_t>(repetition));
  const Draws draws = DrawRepetition(stream);
  DataSet data;
  data.path = "synthetic";
  data.columns = {{FindColumn("phi"), {}, 0}, {FindColumn("l_m"), {}, 0}};
  for (size_t k = 0; k < truth_rows.size(); k += kEvery) {
    data.t.push_back(truth_rows[k].t);
    data.lines.push_back(0);
    data.columns[0].values.push_back(truth_rows[k].phi + kSigmaPhi * stream.Next());
    data.columns[1].values.push_back(truth_rows[k].l_m + kSigmaLm * stream.Next());
  }
  for (DataColumn& c : data.columns) c.measured = static_cast<long>(c.values.size());
  Problem problem;
  problem.data = std::move(data);
  problem.column_sigma = {kSigmaPhi, kSigmaLm};
  problem.column_sigma_given = {true, true};
  RunModel run;
  run.name = "study";
  run.base = SyntheticTruth(settings, draws.truth);
  run.compare_data = true;
  for (size_t j = 0; j < FittedParameters().size(); ++j) {
    const Fitted& f = FittedParameters()[j];
    Parameter par;
    par.name = f.options.front();
    par.options = f.options;
    par.unit = FindOption(par.name)->unit;
    par.start = draws.start[j];
    par.lower = f.lower;
    par.upper = f.upper;
    for (const std::string& option : f.options) SetOption(run.base, option, FormatDouble(par.start));
    problem.parameters.push_back(par);
  }
  problem.runs.push_back(run);
  return problem;
}

CoverageResult RunCoverage(const CoverageSettings& settings) {
  const auto t0 = std::chrono::steady_clock::now();
  CoverageResult result;
  result.settings = settings;
  for (const Fitted& f : FittedParameters()) result.parameters.push_back({f.options.front(), f.lower, f.upper});
  const long n = settings.repetitions;
  const size_t p = FittedParameters().size();
  result.repetitions.assign(static_cast<size_t>(n), {});
  FitOptions options = settings.fit;
  options.threads = 1;
  std::vector<std::string> truth_failures(static_cast<size_t>(n));
  ParallelFor(n, settings.threads, [&](long i, int) {
    CoverageRepetition& rep = result.repetitions[static_cast<size_t>(i)];
    rep.truth = DrawTruth(i);
    std::vector<TrajectoryRow> rows;
    const SimResult truth = Simulate(SyntheticTruth(settings, rep.truth), [&](const TrajectoryRow& r) { rows.push_back(r); });
    if (!truth.ok()) {
      truth_failures[static_cast<size_t>(i)] = truth.message;
      return;
    }
    const Problem problem = SyntheticProblem(settings, i, rows);
    rep.start = problem.Start();
    rep.fitted = rep.lower95 = rep.upper95 = std::vector<double>(p, kUnset);
    rep.identifiable.assign(p, false);
    try {
      const FitOutcome outcome = RunFit(problem, options);
      rep.fit_wall_s = outcome.wall_s;
      rep.evaluations = outcome.evaluations;
      const Analysis& a = outcome.Best().Best().analysis;
      for (size_t j = 0; j < p; ++j) {
        rep.fitted[j] = a.parameters[j].value;
        rep.lower95[j] = a.parameters[j].lower95;
        rep.upper95[j] = a.parameters[j].upper95;
        rep.identifiable[j] = a.parameters[j].identifiable;
      }
    } catch (const SimulationFailure&) {
      rep.failed = true;
    }
  });
  for (long i = 0; i < n; ++i) {
    if (!truth_failures[static_cast<size_t>(i)].empty())
      throw SimulationFailure("the synthetic run of repetition " + std::to_string(i) + " with its true parameters failed: " +
                              truth_failures[static_cast<size_t>(i)]);
    const CoverageRepetition& rep = result.repetitions[static_cast<size_t>(i)];
    result.failed += rep.failed;
    bool all = !rep.failed;
    for (size_t j = 0; j < p && !rep.failed; ++j) {
      const bool interval = std::isfinite(rep.lower95[j]) && std::isfinite(rep.upper95[j]);
      const bool in = interval && rep.lower95[j] <= rep.truth[j] && rep.truth[j] <= rep.upper95[j];
      result.parameters[j].covered += in;
      result.parameters[j].no_interval += !interval;
      result.parameters[j].flagged += !rep.identifiable[j];
      all = all && in;
    }
    result.all_covered += all;
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

nlohmann::ordered_json CoverageJson(const CoverageResult& r) {
  nlohmann::ordered_json j;
  j["repetitions"] = r.settings.repetitions;
  j["t_end"] = r.settings.t_end;
  j["starts"] = r.settings.fit.starts;
  j["max_evals"] = r.settings.fit.max_evals;
  j["required"] = kCoverageRequired;
  j["pass"] = r.Pass();
  j["failed"] = r.failed;
  j["all_covered"] = r.all_covered;
  j["parameters"] = nlohmann::ordered_json::array();
  for (const auto& p : r.parameters)
    j["parameters"].push_back({{"name", p.name}, {"lower", p.lower}, {"upper", p.upper}, {"covered", p.covered},
                               {"not_identifiable", p.flagged}, {"no_interval", p.no_interval}});
  j["runs"] = nlohmann::ordered_json::array();
  auto numbers = [](const std::vector<double>& v) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (double x : v) a.push_back(std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr));
    return a;
  };
  for (const CoverageRepetition& rep : r.repetitions)
    j["runs"].push_back({{"truth", numbers(rep.truth)}, {"start", numbers(rep.start)},
                         {"fitted", numbers(rep.fitted)}, {"lower95", numbers(rep.lower95)},
                         {"upper95", numbers(rep.upper95)}, {"failed", rep.failed},
                         {"evaluations", rep.evaluations}, {"fit_wall_s", rep.fit_wall_s}});
  j["longest_fit_s"] = r.LongestFit();
  j["wall_s"] = r.wall_s;
  return j;
}

void PrintCoverage(const CoverageResult& r, std::ostream& out) {
  const long n = r.settings.repetitions;
  out << "tra fit --coverage: " << n << " truths drawn in the box, each fitted (fit.starts = " << r.settings.fit.starts
      << ", fit.max_evals = " << r.settings.fit.max_evals << ") from a start "
      << Significant(100 * kCoverageStartOffset, 2) << " % off, " << FormatDouble(r.settings.t_end)
      << " s of Case 1 with the PID (src/fit/coverage.hpp); " << r.failed << " failed\n";
  for (const auto& p : r.parameters)
    out << "  " << std::left << std::setw(12) << p.name << std::right << " in [" << FormatDouble(p.lower) << ", "
        << FormatDouble(p.upper) << "]: inside the 95 % interval in " << p.covered << " of " << n << " ("
        << Significant(100.0 * static_cast<double>(p.covered) / static_cast<double>(n), 3) << " %), not identifiable in "
        << p.flagged << ", no interval in " << p.no_interval << "\n";
  std::vector<double> times;
  for (const CoverageRepetition& rep : r.repetitions) times.push_back(rep.fit_wall_s);
  std::sort(times.begin(), times.end());
  out << "  all inside in " << r.all_covered << " of " << n << "; per 3-parameter fit: median "
      << Significant(times[times.size() / 2], 3) << " s, longest " << Significant(r.LongestFit(), 3)
      << " s; total " << Significant(r.wall_s, 3) << " s\n";
  out << "  verdict: " << (r.Pass() ? "PASS" : "FAIL") << ": every parameter's 95 % interval must hold its truth in "
      << "at least " << Significant(100 * kCoverageRequired, 2) << " % of the repetitions\n";
}

}  // namespace tra::fit
