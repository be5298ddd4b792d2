// The cross-check of an ensemble run with a method other than CVODE: a few
// of its samples simulated again with CVODE (sim.method=adams) at the same
// tolerances, and the largest differences of the trajectories and of the
// metrics (mc.crosscheck).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "montecarlo/study.hpp"

namespace tra::montecarlo {

/// The accuracy contract the cross-check holds the two methods to: their
/// grid values of phi and l_m within 1e-6 rad and 1e-6 m of each other.
inline constexpr double kCrosscheckPhiRad = 1e-6;
inline constexpr double kCrosscheckLmM = 1e-6;

struct CrosscheckResult {
  std::vector<std::uint64_t> runs;  ///< the samples checked
  std::string method;               ///< the study's sim.method
  double phi_rad = 0;               ///< max |phi - phi_cvode| over the grid rows, samples and controllers
  double l_m_m = 0;                 ///< the same for l_m
  std::uint64_t phi_run = 0;        ///< where phi_rad was found
  std::string phi_controller;
  /// Per metric: the largest |value - value_cvode| over the samples and controllers.
  std::vector<double> metric_difference;
  int largest_metric = -1;          ///< the metric with the largest relative difference
  double largest_relative = 0;      ///< |a - b| / max(|b|, 1e-12) of that metric
  int mismatched_status = 0;        ///< (sample, controller) pairs whose status differs
  bool passed() const { return mismatched_status == 0 && phi_rad <= kCrosscheckPhiRad && l_m_m <= kCrosscheckLmM; }
};

/// The runs checked: n indices spread evenly over 0..runs-1 (all when n >= runs).
std::vector<std::uint64_t> CrosscheckRuns(std::uint64_t runs, std::uint64_t n);

/// Simulates the samples of CrosscheckRuns(study.mc.runs, study.mc.crosscheck)
/// with the study's method and with CVODE Adams, on `threads` threads.
CrosscheckResult Crosscheck(const Study& study, int threads);

/// The cross-check of a finished study (Crosscheck), or none when the study
/// runs on CVODE (sim.method adams or bdf) or mc.crosscheck = 0.
std::optional<CrosscheckResult> StudyCrosscheck(const Study& study, int threads);

/// summary.json's "crosscheck".
nlohmann::ordered_json CrosscheckJson(const CrosscheckResult& result);
/// CrosscheckJson read back.
/// @throws nlohmann::ordered_json::exception for a missing key or a wrong type,
///         std::invalid_argument if "passed" does not agree with the differences.
CrosscheckResult CrosscheckFromJson(const nlohmann::ordered_json& json);

/// One line for the terminal and the report.
std::string CrosscheckText(const CrosscheckResult& result);

}  // namespace tra::montecarlo
