#include "fit/coverage.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <ostream>

#include "base/errors.hpp"
#include "base/format.hpp"
#include "base/number.hpp"
#include "base/parallel.hpp"
#include "fit/run.hpp"
#include "model/noise.hpp"
#include "model/options.hpp"
#include "sim/simulator.hpp"

namespace tra::fit {
namespace {

// The fitted parameters: options, truth, bounds.
struct Truth {
  std::vector<std::string> options;
  double value, lower, upper;
};

const std::vector<Truth>& Truths() {
  static const std::vector<Truth> truths = {
      {{"mass.J_m"}, 1.25, 0.8, 2.5},
      {{"mass.mu_k", "mass.mu_s"}, 0.08, 0.02, 0.2},
      {{"mass.l_init"}, -0.1, -0.3, 0.1},
  };
  return truths;
}

constexpr double kSigmaPhi = 0.002;  // rad
constexpr double kSigmaLm = 0.002;   // m
constexpr long kEvery = 10;          // data every 10th sample: 10 ms

// A uniform on (0, 1) from the stream: Phi(z) of a standard normal z.
double Uniform(NormalStream& stream) { return 0.5 * std::erfc(-stream.Next() / std::sqrt(2.0)); }

}  // namespace

Params SyntheticTruth(const CoverageSettings& settings) {
  Params p;
  SetOption(p, "controller.type", "pid");
  SetOption(p, "sim.method", "dopri5");
  p.sim.t_end = settings.t_end;
  for (const Truth& t : Truths())
    for (const std::string& option : t.options) SetOption(p, option, FormatDouble(t.value));
  p.Validate();
  return p;
}

Problem SyntheticProblem(const CoverageSettings& settings, long repetition, const std::vector<TrajectoryRow>& truth_rows) {
  NormalStream stream(kCoverageSeed + static_cast<std::uint64_t>(repetition));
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
  run.base = SyntheticTruth(settings);
  run.compare_data = true;
  for (const Truth& t : Truths()) {
    Parameter par;
    par.name = t.options.front();
    par.options = t.options;
    par.unit = FindOption(par.name)->unit;
    par.start = t.value * (1.0 + 0.2 * (2.0 * Uniform(stream) - 1.0));
    par.lower = t.lower;
    par.upper = t.upper;
    for (const std::string& option : t.options) SetOption(run.base, option, FormatDouble(par.start));
    problem.parameters.push_back(par);
  }
  problem.runs.push_back(run);
  return problem;
}

CoverageResult RunCoverage(const CoverageSettings& settings) {
  const auto t0 = std::chrono::steady_clock::now();
  CoverageResult result;
  result.settings = settings;
  std::vector<TrajectoryRow> truth_rows;
  const SimResult truth = Simulate(SyntheticTruth(settings), [&](const TrajectoryRow& r) { truth_rows.push_back(r); });
  if (!truth.ok()) throw SimulationFailure("the synthetic run with the true parameters failed: " + truth.message);
  for (const Truth& t : Truths()) result.parameters.push_back({t.options.front(), t.value, 0, 0});
  const long n = settings.repetitions;
  std::vector<std::vector<int>> covered(static_cast<size_t>(n));
  std::vector<int> flagged_rows(static_cast<size_t>(n) * Truths().size(), 0);
  std::vector<bool> failed(static_cast<size_t>(n), false);
  result.fit_wall_s.assign(static_cast<size_t>(n), 0.0);
  result.evaluations.assign(static_cast<size_t>(n), 0);
  FitOptions options;
  options.threads = 1;
  ParallelFor(n, settings.threads, [&](long i, int) {
    const Problem problem = SyntheticProblem(settings, i, truth_rows);
    covered[static_cast<size_t>(i)].assign(Truths().size(), 0);
    try {
      const FitOutcome outcome = RunFit(problem, options);
      result.fit_wall_s[static_cast<size_t>(i)] = outcome.wall_s;
      result.evaluations[static_cast<size_t>(i)] = outcome.evaluations;
      const Analysis& a = outcome.Best().analysis;
      for (size_t j = 0; j < Truths().size(); ++j) {
        const ParameterStats& s = a.parameters[j];
        flagged_rows[static_cast<size_t>(i) * Truths().size() + j] = !s.identifiable;
        covered[static_cast<size_t>(i)][j] =
            s.identifiable && s.lower95 <= Truths()[j].value && Truths()[j].value <= s.upper95;
      }
    } catch (const SimulationFailure&) {
      failed[static_cast<size_t>(i)] = true;
    }
  });
  for (long i = 0; i < n; ++i) {
    result.failed += failed[static_cast<size_t>(i)];
    bool all = !failed[static_cast<size_t>(i)];
    for (size_t j = 0; j < Truths().size(); ++j) {
      result.parameters[j].covered += covered[static_cast<size_t>(i)][j];
      result.parameters[j].flagged += flagged_rows[static_cast<size_t>(i) * Truths().size() + j];
      all = all && covered[static_cast<size_t>(i)][j];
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
  j["failed"] = r.failed;
  j["all_covered"] = r.all_covered;
  j["parameters"] = nlohmann::ordered_json::array();
  for (const auto& p : r.parameters)
    j["parameters"].push_back({{"name", p.name}, {"truth", p.truth}, {"covered", p.covered}, {"flagged", p.flagged}});
  j["fit_wall_s"] = r.fit_wall_s;
  j["evaluations"] = r.evaluations;
  j["wall_s"] = r.wall_s;
  return j;
}

void PrintCoverage(const CoverageResult& r, std::ostream& out) {
  const long n = r.settings.repetitions;
  out << "tra fit --coverage: " << n << " synthetic fits of " << FormatDouble(r.settings.t_end)
      << " s (src/fit/coverage.hpp), " << r.failed << " failed\n";
  for (const auto& p : r.parameters)
    out << "  " << std::left << std::setw(12) << p.name << std::right << " truth " << std::setw(6)
        << FormatDouble(p.truth) << ": inside the 95 % interval in " << p.covered << " of " << n << " ("
        << Significant(100.0 * static_cast<double>(p.covered) / static_cast<double>(n), 3)
        << " %), not identifiable in " << p.flagged << "\n";
  std::vector<double> times = r.fit_wall_s;
  std::sort(times.begin(), times.end());
  out << "  all inside in " << r.all_covered << " of " << n << "; per fit: median "
      << Significant(times[times.size() / 2], 3) << " s, max " << Significant(times.back(), 3) << " s; total "
      << Significant(r.wall_s, 3) << " s\n";
}

}  // namespace tra::fit
