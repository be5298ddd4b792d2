#include "optimize/heldout_set.hpp"

#include <cmath>
#include <limits>

#include "base/errors.hpp"
#include "base/text.hpp"
#include "montecarlo/stats.hpp"
#include "optimize/objective.hpp"

namespace tra::optimize {

namespace {

double Mean(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

}  // namespace

HeldOutControllerDoc PooledFigures(const std::vector<HeldOutRun>& runs) {
  std::vector<double> rmse, tv, effort;
  std::uint64_t lost = 0;
  for (const HeldOutRun& r : runs) {
    lost += r.lost;
    if (!std::isfinite(r.rmse_deg)) continue;
    rmse.push_back(r.rmse_deg);
    if (std::isfinite(r.tv_u)) tv.push_back(r.tv_u);
    if (std::isfinite(r.effort)) effort.push_back(r.effort);
  }
  HeldOutControllerDoc m;
  m.rmse_mean = Mean(rmse);
  m.rmse_p50 = Quantile(rmse, 0.5);
  m.rmse_p95 = Quantile(rmse, 0.95);
  m.tv_mean = Mean(tv);
  m.effort_mean = Mean(effort);
  m.fail_probability = runs.empty() ? 0 : static_cast<double>(lost) / static_cast<double>(runs.size());
  montecarlo::WilsonInterval(lost, runs.size(), 1.959963984540054, m.fail_lo, m.fail_hi);
  return m;
}

HeldOutSet ReadHeldOutSet(const std::vector<std::string>& dirs, const std::string& readme_dir,
                          const std::string& option) {
  HeldOutSet out;
  out.option = option;
  const auto summaries = ReadHeldOutSummaries(dirs, readme_dir, option);
  std::vector<HeldOutGainSet> sets;
  std::vector<std::vector<std::string>> case_keys;  // [gain set][folder]
  for (size_t k = 0; k < dirs.size(); ++k) {
    const auto& [label, summary] = summaries[k];
    out.folders.push_back({label, summary});
    if (k == 0) {
      out.seed = summary.seed;
      out.runs_per_case = summary.runs;
    } else if (summary.seed != out.seed) {
      throw UsageError(option + ": " + dirs[k] + " ran mc.seed " + std::to_string(summary.seed) + ", " + dirs[0] +
                       " mc.seed " + std::to_string(out.seed) + ": the folders of one held-out set share their samples");
    }
    size_t g = 0;
    while (g < sets.size() && sets[g].title != summary.title) ++g;
    if (g == sets.size()) {
      sets.push_back({summary.title, {}, {}});
      case_keys.emplace_back();
      out.titles.push_back(summary.title);
    }
    for (size_t c = 0; c < case_keys[g].size(); ++c)
      if (case_keys[g][c] == summary.case_key)
        throw UsageError(option + ": " + dirs[k] + " is the same case (" + summary.case_label + ") of the " +
                         summary.title + " as " + sets[g].labels[c] + ": one folder per case and gain set");
    const size_t c = case_keys[g].size();
    if (g > 0 && (c >= case_keys[0].size() || case_keys[0][c] != summary.case_key))
      throw UsageError(option + ": " + dirs[k] + " (" + summary.case_label + ") is folder " + std::to_string(c + 1) +
                       " of the " + summary.title + ", but the " + sets[0].title + "'s folder " + std::to_string(c + 1) +
                       (c < case_keys[0].size() ? " is another case (" + out.cases[c] + ")"
                                                : " does not exist") +
                       ": give each gain set's folders in the baseline's order of cases");
    case_keys[g].push_back(summary.case_key);
    sets[g].labels.push_back(label);
    sets[g].cases.push_back(ReadHeldOutRuns(dirs[k], option));
    if (g == 0) out.cases.push_back(summary.case_label);
  }
  for (size_t g = 0; g < sets.size(); ++g) {
    std::map<std::string, double> gains;
    for (const auto& f : out.folders)
      if (f.summary.title == sets[g].title) gains = f.summary.gains;
    for (const std::string controller : {"pid", "aismc"}) {
      const std::vector<HeldOutRun> runs = PooledRuns(sets[g], controller);
      if (!runs.empty()) out.rows.push_back({sets[g].title, controller, PooledFigures(runs), gains});
    }
  }
  out.paired = CompareHeldOut(sets, option);
  return out;
}

void CheckConfirmation(const HeldOutSet& selection, const HeldOutSet& confirmation) {
  if (confirmation.titles != selection.titles)
    throw UsageError("--confirm: its gain sets (" + Join(confirmation.titles, ", ") + ") are not those of --heldout (" +
                     Join(selection.titles, ", ") + "), in that order");
  if (confirmation.cases != selection.cases)
    throw UsageError("--confirm: its cases (" + Join(confirmation.cases, "; ") + ") are not those of --heldout (" +
                     Join(selection.cases, "; ") + ")");
  if (confirmation.seed == selection.seed)
    throw UsageError("--confirm: its folders ran mc.seed " + std::to_string(confirmation.seed) +
                     ", as the --heldout folders: the same samples and noise cannot confirm what they chose; run the "
                     "confirmation set with another mc.seed");
}

}  // namespace tra::optimize
