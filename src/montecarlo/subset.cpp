#include "montecarlo/subset.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "base/errors.hpp"
#include "base/files.hpp"
#include "base/format.hpp"
#include "base/normal_stream.hpp"
#include "base/number.hpp"
#include "base/parallel.hpp"
#include "io/csv.hpp"
#include "model/options.hpp"
#include "montecarlo/engine.hpp"
#include "montecarlo/json_number.hpp"
#include "montecarlo/random.hpp"
#include "montecarlo/run.hpp"

namespace tra::montecarlo {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTargetCov = 0.1;

// The index of the requirement mc.subset.requirement names (MakeStudy checked it).
size_t RequirementIndex(const Study& study) {
  const std::string& name = study.mc.subset_requirement;
  return requirements::Find(study.requirements, "mc.subset.requirement = " + name, name);
}

// rho in runs.csv and summary.json: the number, inf or -inf.
std::string RhoCell(double rho) { return FormatDouble(rho); }

// The runs of a level: level l holds the evaluations counted by levels[l].evaluations, in order.
void AssignLevels(ControllerSubset& s) {
  size_t at = 0;
  for (size_t l = 0; l < s.result.levels.size(); ++l)
    for (long k = 0; k < s.result.levels[l].evaluations && at < s.runs.size(); ++k) s.runs[at++].level = static_cast<int>(l);
}

std::string LevelsText(const requirements::SubsetSimulationResult& r) {
  return std::to_string(r.levels.size()) + (r.levels.size() == 1 ? " level" : " levels");
}

}  // namespace

requirements::SubsetSimulationOptions SubsetOptions(const McOptions& mc) {
  requirements::SubsetSimulationOptions o;
  o.level_probability = mc.subset_level_probability;
  o.samples_per_level = static_cast<long>(std::min<std::uint64_t>(mc.subset_samples_per_level, 1000000000));
  o.max_levels = mc.subset_max_levels;
  return o;
}

std::vector<std::string> SubsetInputs(const Study& study, const std::vector<double>& x) {
  std::vector<std::string> texts(study.inputs.size());
  for (size_t j = 0; j < study.inputs.size(); ++j) {
    const Distribution& d = study.inputs[j].distribution;
    // Phi(x) in (0, 1): the quantiles are finite, as for the crude study's points.
    const double u = std::clamp(NormalCdf(x[j]), 0x1p-1022, 1.0 - 0x1p-53);
    texts[j] = d.is_choice() ? d.choices()[d.ChoiceIndex(u)] : FormatDouble(d.Quantile(u));
  }
  return texts;
}

double CrudeRunsForTenPercent(double p) {
  if (!(p > 0)) return std::numeric_limits<double>::quiet_NaN();
  return (1 - p) / (kTargetCov * kTargetCov * p);
}

double SubsetRunsForTenPercent(const requirements::SubsetSimulationResult& r) {
  if (!(r.probability > 0) || !std::isfinite(r.cov)) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(r.evaluations) * (r.cov / kTargetCov) * (r.cov / kTargetCov);
}

std::vector<ControllerSubset> RunSubsetStudy(const Study& study, int threads) {
  const size_t requirement = RequirementIndex(study);
  const requirements::SubsetSimulationOptions options = SubsetOptions(study.mc);
  const int dimension = static_cast<int>(study.inputs.size());
  threads = std::max(1, threads);
  std::vector<Simulator> simulators(static_cast<size_t>(threads));
  const std::vector<double> no_envelope;
  std::vector<ControllerSubset> out;
  for (size_t c = 0; c < study.mc.controllers.size(); ++c) {
    ControllerSubset s;
    s.controller = study.mc.controllers[c];
    auto g = [&](const std::vector<std::vector<double>>& points) {
      std::vector<SubsetRun> runs(points.size());
      ParallelFor(static_cast<long>(points.size()), threads, [&](long i, int worker) {
        SubsetRun& run = runs[static_cast<size_t>(i)];
        run.inputs = SubsetInputs(study, points[static_cast<size_t>(i)]);
        Params p = study.base;
        p.sensor.seed = StudyNoiseSeed(study, 0);
        try {
          for (size_t j = 0; j < run.inputs.size(); ++j) SetOption(p, study.inputs[j].option, run.inputs[j]);
        } catch (const std::invalid_argument& e) {
          run.status = Status::kInvalidParameters;
          run.message = e.what();
          run.rho = -kInf;
          return;
        }
        const Outcome o = SimulateParams(WithController(p, s.controller), study.mc.loss_window,
                                         simulators[static_cast<size_t>(worker)], no_envelope, nullptr, nullptr,
                                         nullptr, &study.requirements);
        run.status = o.status;
        run.message = o.message;
        const double rho = o.ok() && requirement < o.robustness.size() ? o.robustness[requirement] : -kInf;
        run.rho = std::isnan(rho) ? -kInf : rho;  // a run that did not complete violates the requirement
      });
      std::vector<double> values;
      values.reserve(runs.size());
      for (SubsetRun& run : runs) {
        values.push_back(run.rho);
        s.runs.push_back(std::move(run));
      }
      return values;
    };
    NormalStream random(Derive(Derive(study.mc.seed, kTagSubset), c));
    s.result = requirements::SubsetSimulationOfBatches(g, dimension, options, random);
    AssignLevels(s);
    out.push_back(std::move(s));
  }
  return out;
}

std::string SubsetRunsCsv(const Study& study, const std::vector<ControllerSubset>& subsets) {
  std::ostringstream os;
  os << "run,controller,level";
  for (const auto& input : study.inputs) os << "," << input.option;
  os << ",status,rho_" << study.mc.subset_requirement << ",message\n";
  std::uint64_t run = 0;
  for (const ControllerSubset& s : subsets)
    for (const SubsetRun& r : s.runs) {
      os << run++ << "," << ControllerName(s.controller) << "," << r.level;
      for (const std::string& v : r.inputs) os << "," << v;
      os << "," << StatusName(r.status) << "," << RhoCell(r.rho) << "," << QuotedCsvField(r.message) << "\n";
    }
  return os.str();
}

nlohmann::ordered_json SubsetSummaryJson(const Study& study, const std::vector<ControllerSubset>& subsets,
                                         double wall_s, int threads) {
  const size_t requirement = RequirementIndex(study);
  const requirements::SubsetSimulationOptions options = SubsetOptions(study.mc);
  nlohmann::ordered_json j;
  j["estimator"] = "subset";
  j["study_hash"] = StudyHash(study);
  j["seed"] = study.mc.seed;
  j["noise_seed"] = StudyNoiseSeed(study, 0);
  j["level_probability"] = options.level_probability;
  j["samples_per_level"] = options.samples_per_level;
  j["max_levels"] = options.max_levels;
  j["proposal_std"] = options.proposal_std;
  nlohmann::ordered_json controllers = nlohmann::ordered_json::object();
  for (const ControllerSubset& s : subsets) {
    const requirements::SubsetSimulationResult& r = s.result;
    nlohmann::ordered_json levels = nlohmann::ordered_json::array();
    for (const requirements::SubsetLevel& l : r.levels)
      levels.push_back({{"threshold", JsonNumber(l.threshold)},
                        {"conditional_probability", JsonNumber(l.probability)},
                        {"gamma", JsonNumber(l.gamma)},
                        {"acceptance", JsonNumber(l.acceptance)},
                        {"evaluations", l.evaluations}});
    nlohmann::ordered_json sub;
    sub["requirement"] = study.mc.subset_requirement;
    sub["formula"] = study.requirements[requirement].text;
    sub["probability"] = r.probability;
    sub["cov"] = JsonNumber(r.cov);
    sub["interval_2cov"] = {JsonNumber(std::max(0.0, r.probability * (1 - 2 * r.cov))),
                            JsonNumber(r.probability * (1 + 2 * r.cov))};
    sub["runs"] = r.evaluations;
    sub["levels"] = levels;
    sub["converged"] = r.converged;
    sub["crude_runs_for_cov_10pct"] = JsonNumber(CrudeRunsForTenPercent(r.probability));
    sub["subset_runs_for_cov_10pct"] = JsonNumber(SubsetRunsForTenPercent(r));
    controllers[ControllerName(s.controller)]["subset"] = sub;
  }
  j["controllers"] = controllers;
  j["performance"] = {{"wall_s", wall_s}, {"threads", threads}};
  return j;
}

std::string SubsetConsoleText(const Study& study, const std::vector<ControllerSubset>& subsets) {
  std::ostringstream out;
  const std::string& name = study.mc.subset_requirement;
  for (const ControllerSubset& s : subsets) {
    const requirements::SubsetSimulationResult& r = s.result;
    out << "subset simulation " << ControllerName(s.controller) << ": P(rho_" << name
        << " < 0) = " << Significant(r.probability, 3) << " (c.o.v. " << Significant(r.cov, 2) << ", "
        << r.evaluations << " runs, " << LevelsText(r) << ")\n";
    if (!r.converged) {
      out << "  not converged: mc.subset.max_levels = " << study.mc.subset_max_levels
          << " levels ran out before N p0 = "
          << std::lround(static_cast<double>(study.mc.subset_samples_per_level) * study.mc.subset_level_probability)
          << " runs of a level violated the requirement; "
          << (r.probability > 0 ? "the estimate rests on fewer violations and its c.o.v. is rough"
                                : "no run violated it, so P = 0 says only that P is below about p0^(levels - 1) / N")
          << "\n";
    }
    const double crude = CrudeRunsForTenPercent(r.probability), subset = SubsetRunsForTenPercent(r);
    if (std::isfinite(crude) && std::isfinite(subset))
      out << "  for a c.o.v. of 10 %: crude Monte Carlo needs " << Significant(crude, 3)
          << " runs, subset simulation about " << Significant(subset, 3) << " (it used " << r.evaluations << ")\n";
  }
  out << "  (c.o.v.: Au and Beck's estimate, levels taken as uncorrelated, so it may be optimistic; every run has the "
         "sensor noise of the crude study's run 0)\n";
  return out.str();
}

std::string SubsetReportMarkdown(const Study& study, const std::vector<ControllerSubset>& subsets) {
  const size_t requirement = RequirementIndex(study);
  const std::string& name = study.mc.subset_requirement;
  std::ostringstream md;
  md << "# " << study.mc.title << ": subset simulation\n\n"
     << "The probability that a run violates the requirement `" << name << " = "
     << study.requirements[requirement].text << "`, P(rho_" << name
     << " < 0), estimated by subset simulation (Au and Beck 2001) over the " << study.inputs.size()
     << (study.inputs.size() == 1 ? " uncertain input" : " uncertain inputs") << ", each controller separately. A run that does not complete counts as a violation. Every "
        "run has one sensor-noise realisation (that of the crude study's run 0). The c.o.v. is Au and Beck's "
        "estimate, which takes the levels as uncorrelated: it may be optimistic. Settings: p0 = "
     << FormatDouble(study.mc.subset_level_probability) << ", N = " << study.mc.subset_samples_per_level
     << " runs per level, at most " << study.mc.subset_max_levels << " levels, mc.seed = " << study.mc.seed << ".\n\n";
  std::vector<std::vector<std::string>> rows;
  for (const ControllerSubset& s : subsets) {
    const requirements::SubsetSimulationResult& r = s.result;
    rows.push_back({ControllerName(s.controller), Significant(r.probability, 3), Significant(r.cov, 2),
                    std::to_string(r.evaluations), std::to_string(r.levels.size()), r.converged ? "yes" : "no",
                    Significant(CrudeRunsForTenPercent(r.probability), 3), Significant(SubsetRunsForTenPercent(r), 3)});
  }
  md << MarkdownTable({"controller", "P(rho < 0)", "c.o.v.", "runs", "levels", "converged",
                       "crude runs for 10 %", "subset runs for 10 %"},
                      "lrrrrlrr", rows)
     << "\n## When subset simulation pays\n\n";
  for (const ControllerSubset& s : subsets) {
    const requirements::SubsetSimulationResult& r = s.result;
    const double crude = CrudeRunsForTenPercent(r.probability), subset = SubsetRunsForTenPercent(r);
    md << "- " << ControllerName(s.controller) << ": ";
    if (!std::isfinite(crude) || !std::isfinite(subset)) {
      md << "no run violated the requirement within " << r.levels.size()
         << " levels, so no comparison can be made (P is below about p0^(levels - 1) / N).\n";
      continue;
    }
    md << "crude Monte Carlo needs (1 - P) / (0.01 P) = " << Significant(crude, 3)
       << " runs for a c.o.v. of 10 %; subset simulation used " << r.evaluations << " for a c.o.v. of "
       << Significant(r.cov, 2) << " and would need about " << Significant(subset, 3) << " for 10 % ("
       << (subset < crude ? "it pays, by a factor " + Significant(crude / subset, 3)
                          : std::string("it does not pay: the event is not rare enough"))
       << ")" << (r.converged ? "" : "; it did not converge, so the estimate is rough") << ".\n";
  }
  md << "\n## Levels\n\n";
  for (const ControllerSubset& s : subsets) {
    std::vector<std::vector<std::string>> levels;
    for (size_t l = 0; l < s.result.levels.size(); ++l) {
      const requirements::SubsetLevel& v = s.result.levels[l];
      levels.push_back({std::to_string(l), Significant(v.threshold, 4), Significant(v.probability, 3),
                        Significant(v.gamma, 3), Significant(v.acceptance, 3), std::to_string(v.evaluations)});
    }
    md << "### " << ControllerName(s.controller) << "\n\n"
       << MarkdownTable({"level", "threshold", "conditional P", "gamma", "acceptance", "runs"}, "rrrrrr", levels)
       << "\n";
  }
  md << "Files: runs.csv (every run with its level), summary.json, study.ini.\n";
  return md.str();
}

std::string RunSubsetCommand(const Study& study, const std::string& dir, int threads, bool report) {
  RefuseInterruptedStudy(dir);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<ControllerSubset> subsets = RunSubsetStudy(study, threads);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // A folder holds one study: the files of a crude study that the subset simulation does not write go.
  for (const char* stale : {kEnvelopeCsv, kShardJson, "report.html"}) std::remove((dir + "/" + stale).c_str());
  if (!report) std::remove((dir + "/report.md").c_str());
  FileSet files;
  files.Add(dir + "/" + kStudyIni, StudyIni(study));
  files.Add(dir + "/" + kRunsCsv, SubsetRunsCsv(study, subsets));
  if (report) files.Add(dir + "/report.md", SubsetReportMarkdown(study, subsets));
  files.Add(dir + "/" + kSummaryJson, SubsetSummaryJson(study, subsets, wall_s, threads).dump(1) + "\n");
  files.Commit();
  std::ostringstream out;
  out << SubsetConsoleText(study, subsets) << "wrote " << dir << "/runs.csv, summary.json, study.ini"
      << (report ? ", report.md" : "") << " (" << Significant(wall_s, 3) << " s on " << threads << " thread(s))\n";
  return out.str();
}

}  // namespace tra::montecarlo
