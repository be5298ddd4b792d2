// The worst case of a Monte Carlo study's uncertainty set: the inputs, inside
// the [uncertain] box, that maximise one metric of a controller, searched by
// Maximise (worstcase/search.hpp: a design over the box, DIRECT-L, BOBYQA
// polishes, a space-filling check), every evaluation on the same sensor noise
// (the study's sensor.seed: common random numbers), so that the metric is a
// deterministic function of the inputs and the search compares like with like.
// What it finds is the largest value found, with its evidence, not a proven maximum.
//
// With worstcase.requirement the search is a falsification: it minimises the
// robustness rho of one of the study's requirements (it maximises -rho), each
// rho from the same run as the metrics; a run that does not complete counts
// as rho = -inf (a requirement that cannot be checked is not met). What it
// finds is the least rho found: a violation when it is negative, and when it
// is not, no violation found, never a proof that there is none.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "config/option.hpp"
#include "montecarlo/run.hpp"
#include "montecarlo/study.hpp"
#include "worstcase/search.hpp"

namespace tra::worstcase {

/// The [worstcase] settings (also --worstcase.key=value).
struct WorstcaseOptions {
  std::string metric = "rmse_deg";  ///< worstcase.metric: maximised (every metric: lower is better)
  std::string requirement;          ///< worstcase.requirement: a requirement whose rho is minimised instead; "" for none
  bool stop_at_violation = false;   ///< worstcase.stop_at_violation: stop at the first evaluation with rho < 0
  double sigma_bound = 3;           ///< worstcase.sigma_bound: normal and lognormal inputs searched within +-k sigma
  std::uint64_t samples = 0;        ///< worstcase.samples: Monte Carlo samples run for comparison (without --compare)
  SearchOptions search;             ///< the search's settings (worstcase.max_vertices, ...)

  /// @throws config::InvalidOption naming the option and the rule.
  void Validate() const;
};

const config::OptionTable<WorstcaseOptions>& WorstcaseTable();

/// uniform(a, b) and truncnormal(.., a, b): [a, b]; normal(mu, s): mu -+ k s;
/// lognormal(mu, s): exp(mu -+ k s).
/// @throws UsageError for a choice input (no box) or a bound that is not finite.
Box MakeBox(const montecarlo::Study& study, double sigma_bound);

/// The box as text for messages: "mass.m in [-5, -1] (support), ...".
std::string BoxText(const montecarlo::Study& study, const Box& box);

/// The requirement named by worstcase.requirement: its index in study.requirements, -1 when none is named.
/// @throws UsageError "worstcase.requirement: ..." naming the study's
///         requirements when it names none of them (or the study has none).
int FindRequirement(const montecarlo::Study& study, const WorstcaseOptions& options);

/// The search for one controller.
struct Search {
  ControllerType controller = ControllerType::kPid;
  double nominal_value = 0;  ///< the metric (the rho of a requirement search) at the study's nominal inputs
  Maximum found;             ///< the search's result and evidence (of -rho for a requirement search)
  bool falsification = false;  ///< a requirement search (worstcase.requirement)
  /// The worst value found: the largest of the metric, or the least rho (-inf
  /// for a run that did not complete); NaN when none.
  double value = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> inputs;  ///< the inputs of `value` (empty when none)
  long index = -1;             ///< its evaluation
  bool violated() const { return falsification && value < 0; }
};

/// Params of the study's base with the inputs set to `inputs` (as FormatDouble text).
/// @throws std::invalid_argument if an option refuses a value.
Params ParamsAt(const montecarlo::Study& study, const std::vector<double>& inputs, ControllerType controller);

/// Maximises metric `metric` of `controller` over `box` (Maximise on the model:
/// a run that does not complete is no value of the metric; it is recorded).
/// @throws UsageError naming the inputs and their ranges when no evaluation of
///         the design completes (the box holds no usable case).
Search FindWorstCase(const montecarlo::Study& study, const WorstcaseOptions& options, const Box& box,
                     ControllerType controller, const SearchProgress& progress = {});

/// history.csv: eval,controller,phase,polish,<inputs...>,status,<metric>
/// (rho_NAME for a requirement search: the rho, -inf for a run that did not complete).
std::string HistoryCsv(const montecarlo::Study& study, const WorstcaseOptions& options,
                       const std::vector<Search>& searches);

}  // namespace tra::worstcase
