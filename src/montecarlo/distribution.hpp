// The distributions of the [uncertain] section, each sampled by its inverse
// CDF from a point u in (0, 1), so that Latin hypercube and Sobol points map
// onto it as well as independent ones.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace tra::montecarlo {

/// One distribution, as written in a study file:
///
/// | text | law | parameters |
/// |---|---|---|
/// | `uniform(a, b)` | U(a, b) | a < b |
/// | `normal(mu, sigma)` | N(mu, sigma^2) | sigma > 0 |
/// | `truncnormal(mu, sigma, a, b)` | N(mu, sigma^2) conditioned on [a, b] | sigma > 0, a < b, P(a <= X <= b) > 1e-300 |
/// | `lognormal(mu, sigma)` | exp(N(mu, sigma^2)): mu, sigma of ln X (median e^mu) | sigma > 0 |
/// | `choice(v1, v2, ...)` | each listed value with probability 1/n (repeat a value to weight it) | n >= 1 |
///
/// Numbers are read like the simulate options (finite decimals); choice
/// values are kept as text and given to the option as they are, so a choice
/// works for every option, enumerations included.
class Distribution {
 public:
  enum class Kind { kUniform, kNormal, kTruncNormal, kLogNormal, kChoice };

  /// Parses `text`.
  /// @throws std::invalid_argument with the rule broken ("uniform(a, b) needs a < b, has 'uniform(2, 1)'").
  static Distribution Parse(const std::string& text);

  bool is_choice() const { return kind_ == Kind::kChoice; }
  /// The parameters in the order written (empty for choice).
  const std::vector<double>& parameters() const { return parameters_; }
  /// The values of a choice, as written (trimmed).
  const std::vector<std::string>& choices() const { return choices_; }

  /// Inverse CDF at u in (0, 1) (not for choice). Monotone non-decreasing in u;
  /// truncnormal's result is clamped to [a, b].
  double Quantile(double u) const;
  /// The index of the choice value at u in (0, 1): floor(u n), at most n - 1.
  std::size_t ChoiceIndex(double u) const;
  /// CDF at x (not for choice).
  double Cdf(double x) const;
  /// The closed range the values lie in: [a, b] for uniform and truncnormal,
  /// (0, inf) for lognormal, (-inf, inf) for normal (not for choice).
  std::pair<double, double> Support() const;
  /// Exact mean and variance (not for choice).
  double Mean() const;
  double Variance() const;

  /// Canonical text: the name and the parameters in shortest round-trip form,
  /// "uniform(2.5, 3.5)"; Parse(ToString()) gives the same distribution.
  std::string ToString() const;

 private:
  Kind kind_ = Kind::kUniform;
  std::vector<double> parameters_;
  std::vector<std::string> choices_;
};

/// The standard normal CDF and its inverse (std::erfc and Boost.Math erfc_inv,
/// accurate to a few ulp in both tails).
double NormalCdf(double x);
double NormalQuantile(double u);

}  // namespace tra::montecarlo
