// The worst case of a Monte Carlo study's uncertainty set: the inputs, inside
// the [uncertain] box, that maximise one metric of a controller, searched by
// Maximise (worstcase/search.hpp: a design over the box, DIRECT-L, BOBYQA
// polishes, a space-filling check), every evaluation on the same sensor noise
// (the study's sensor.seed: common random numbers), so that the metric is a
// deterministic function of the inputs and the search compares like with like.
// What it finds is the largest value found, with its evidence, not a proven maximum.
#pragma once

#include <cstdint>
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

/// The search for one controller.
struct Search {
  ControllerType controller = ControllerType::kPid;
  double nominal_value = 0;  ///< the metric at the study's nominal inputs
  Maximum found;             ///< the largest value found and the evidence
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

/// history.csv: eval,controller,phase,polish,<inputs...>,status,<metric>.
std::string HistoryCsv(const montecarlo::Study& study, const WorstcaseOptions& options,
                       const std::vector<Search>& searches);

}  // namespace tra::worstcase
