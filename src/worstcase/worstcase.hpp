// The worst case of a Monte Carlo study's uncertainty set: the inputs, inside
// the [uncertain] box, that maximise one metric of a controller. A global
// search (NLopt GN_DIRECT_L, deterministic) then a local polish (LN_BOBYQA)
// over the box, every evaluation on the same sensor noise (the study's
// sensor.seed: common random numbers), so that the metric is a deterministic
// function of the inputs and the search compares like with like.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "config/option.hpp"
#include "montecarlo/run.hpp"
#include "montecarlo/study.hpp"

namespace tra::worstcase {

/// The [worstcase] settings (also --worstcase.key=value).
struct WorstcaseOptions {
  std::string metric = "rmse_deg";  ///< worstcase.metric: maximised (every metric: lower is better)
  double sigma_bound = 3;           ///< worstcase.sigma_bound: normal and lognormal inputs searched within +-k sigma
  int global_evals = 300;           ///< worstcase.global_evals: GN_DIRECT_L evaluations
  int local_evals = 100;            ///< worstcase.local_evals: LN_BOBYQA evaluations from the global best
  std::uint64_t samples = 0;        ///< worstcase.samples: Monte Carlo samples run for comparison (without --compare)
  int threads = 0;                  ///< worstcase.threads: controllers searched at a time (0: every hardware thread)

  /// @throws config::InvalidOption naming the option and the rule.
  void Validate() const;
};

const config::OptionTable<WorstcaseOptions>& WorstcaseTable();

/// The box searched: per input [lo, hi], with the reason ("support" or "+-k sigma").
struct Box {
  std::vector<double> lo, hi;
  std::vector<std::string> why;
};

/// uniform(a, b) and truncnormal(.., a, b): [a, b]; normal(mu, s): mu -+ k s;
/// lognormal(mu, s): exp(mu -+ k s).
/// @throws UsageError for a choice input (no box).
Box MakeBox(const montecarlo::Study& study, double sigma_bound);

/// One evaluation of the search.
struct Evaluation {
  long index = 0;
  std::string phase;          ///< "global" or "local"
  std::vector<double> inputs;  ///< the values applied
  Status status = Status::kError;
  double value = 0;           ///< the metric (NaN when the run did not complete)
};

/// The search for one controller.
struct Search {
  ControllerType controller = ControllerType::kPid;
  std::vector<Evaluation> history;
  std::vector<double> worst_inputs;
  double worst_value = 0;
  double nominal_value = 0;
  std::string stop;  ///< NLopt's stop reasons of both phases
};

/// Params of the study's base with the inputs set to `inputs` (as FormatDouble text).
/// @throws std::invalid_argument if an option refuses a value.
Params ParamsAt(const montecarlo::Study& study, const std::vector<double>& inputs, ControllerType controller);

/// Maximises metric `metric` of `controller` over `box`. A run that does not
/// complete counts as -infinity (it is no worst case of the metric: it is recorded).
Search FindWorstCase(const montecarlo::Study& study, const WorstcaseOptions& options, const Box& box,
                     ControllerType controller);

/// history.csv: eval,controller,phase,<inputs...>,status,<metric>.
std::string HistoryCsv(const montecarlo::Study& study, const WorstcaseOptions& options,
                       const std::vector<Search>& searches);

}  // namespace tra::worstcase
