#include "requirements/subset_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include "base/number.hpp"

namespace tra::requirements {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

[[noreturn]] void Refuse(const std::string& field, const std::string& rule, const std::string& value) {
  throw std::invalid_argument("subset simulation: " + field + " must be " + rule + ", is " + value);
}

// g at the points, checked.
std::vector<double> Evaluate(const LimitStateOfBatch& g, const std::vector<std::vector<double>>& points) {
  std::vector<double> values = g(points);
  if (values.size() != points.size())
    throw std::invalid_argument("subset simulation: the limit state returned " + std::to_string(values.size()) +
                                " values for " + std::to_string(points.size()) + " points");
  for (double v : values)
    if (std::isnan(v)) throw std::invalid_argument("subset simulation: the limit state is NaN at a point");
  return values;
}

// Au and Beck's gamma of a level of `chains` chains of `length` states,
// stored chain after chain, from the indicator `in` of the next level (whose
// fraction is p).
double CorrelationFactor(const std::vector<bool>& in, long chains, long length, double p) {
  if (!(p > 0 && p < 1)) return 0;
  const double n = static_cast<double>(chains * length);
  double gamma = 0;
  for (long k = 1; k < length; ++k) {
    long both = 0;
    for (long c = 0; c < chains; ++c)
      for (long s = 0; s + k < length; ++s) both += in[static_cast<size_t>(c * length + s)] && in[static_cast<size_t>(c * length + s + k)];
    const double r = static_cast<double>(both) / (n - static_cast<double>(k * chains)) - p * p;
    gamma += 2.0 * (1.0 - static_cast<double>(k) / static_cast<double>(length)) * r / (p * (1.0 - p));
  }
  return gamma;
}

}  // namespace

void SubsetSimulationOptions::Validate() const {
  if (!(level_probability > 0 && level_probability <= 0.5))
    Refuse("level_probability", "in (0, 0.5]", FormatDouble(level_probability));
  if (samples_per_level < 2) Refuse("samples_per_level", ">= 2", std::to_string(samples_per_level));
  const double chains = static_cast<double>(samples_per_level) * level_probability;
  const long whole = std::lround(chains);
  if (std::fabs(chains - static_cast<double>(whole)) > 1e-9 * chains || whole < 1 || samples_per_level % whole != 0)
    Refuse("samples_per_level * level_probability", "a whole number of chains that divides samples_per_level",
           std::to_string(samples_per_level) + " * " + FormatDouble(level_probability) + " = " + FormatDouble(chains));
  if (max_levels < 1) Refuse("max_levels", ">= 1", std::to_string(max_levels));
  if (!(proposal_std > 0 && std::isfinite(proposal_std)))
    Refuse("proposal_std", "a finite number > 0", FormatDouble(proposal_std));
}

SubsetSimulationResult SubsetSimulationOfBatches(const LimitStateOfBatch& g, int dimension,
                                                 const SubsetSimulationOptions& options, NormalStream& random) {
  options.Validate();
  if (dimension < 1) Refuse("the dimension", ">= 1", std::to_string(dimension));
  const long n = options.samples_per_level;
  const long chains = std::lround(static_cast<double>(n) * options.level_probability);
  const long length = n / chains;
  const size_t d = static_cast<size_t>(dimension);

  SubsetSimulationResult result;
  std::vector<std::vector<double>> x(static_cast<size_t>(n), std::vector<double>(d));
  for (auto& point : x)
    for (double& v : point) v = random.Next();
  std::vector<double> gx = Evaluate(g, x);
  long level_evaluations = n;
  double acceptance = std::numeric_limits<double>::quiet_NaN();
  double product = 1, delta2 = 0;

  for (int level = 0;; ++level) {
    std::vector<long> order(static_cast<size_t>(n));
    std::iota(order.begin(), order.end(), 0L);
    std::stable_sort(order.begin(), order.end(),
                     [&](long a, long b) { return gx[static_cast<size_t>(a)] < gx[static_cast<size_t>(b)]; });
    const long failures = std::count_if(gx.begin(), gx.end(), [](double v) { return v < 0; });
    const bool last = failures >= chains || level + 1 == options.max_levels;

    // The indicator of the next level's region (the chosen seeds: exactly N p0
    // of them, ties in g broken by index), or of the event for the last level.
    std::vector<bool> in(static_cast<size_t>(n), false);
    SubsetLevel info;
    if (last) {
      for (long i = 0; i < n; ++i) in[static_cast<size_t>(i)] = gx[static_cast<size_t>(i)] < 0;
      info.threshold = 0;
      info.probability = static_cast<double>(failures) / static_cast<double>(n);
    } else {
      for (long i = 0; i < chains; ++i) in[static_cast<size_t>(order[static_cast<size_t>(i)])] = true;
      info.threshold = gx[static_cast<size_t>(order[static_cast<size_t>(chains - 1)])];
      info.probability = static_cast<double>(chains) / static_cast<double>(n);
    }
    info.gamma = level == 0 ? 0.0 : CorrelationFactor(in, chains, length, info.probability);
    info.acceptance = acceptance;
    info.evaluations = level_evaluations;
    result.levels.push_back(info);
    result.evaluations += level_evaluations;
    product *= info.probability;
    delta2 += info.probability > 0 ? (1 - info.probability) / (static_cast<double>(n) * info.probability) * (1 + info.gamma)
                                   : kInf;
    if (last) {
      result.converged = failures >= chains;
      result.probability = product;
      result.cov = std::sqrt(delta2);
      return result;
    }
    const double b = info.threshold;
    result.thresholds.push_back(b);

    // The next level: chain c holds states c * length ... c * length + length - 1,
    // its seed (the c-th lowest g) first.
    std::vector<std::vector<double>> next_x(static_cast<size_t>(n));
    std::vector<double> next_g(static_cast<size_t>(n));
    for (long c = 0; c < chains; ++c) {
      next_x[static_cast<size_t>(c * length)] = x[static_cast<size_t>(order[static_cast<size_t>(c)])];
      next_g[static_cast<size_t>(c * length)] = gx[static_cast<size_t>(order[static_cast<size_t>(c)])];
    }
    level_evaluations = 0;
    long moves = 0;
    for (long s = 1; s < length; ++s) {
      std::vector<std::vector<double>> candidates;
      std::vector<long> of_chain;
      for (long c = 0; c < chains; ++c) {
        const std::vector<double>& current = next_x[static_cast<size_t>(c * length + s - 1)];
        std::vector<double> candidate = current;
        bool changed = false;
        for (size_t k = 0; k < d; ++k) {
          const double proposal = current[k] + options.proposal_std * random.Next();
          const double ratio = std::exp(-0.5 * (proposal * proposal - current[k] * current[k]));
          if (random.Uniform() < ratio) {
            candidate[k] = proposal;
            changed = true;
          }
        }
        if (changed) {
          candidates.push_back(std::move(candidate));
          of_chain.push_back(c);
        }
      }
      const std::vector<double> values = candidates.empty() ? std::vector<double>() : Evaluate(g, candidates);
      level_evaluations += static_cast<long>(candidates.size());
      std::vector<bool> moved(static_cast<size_t>(chains), false);
      for (size_t i = 0; i < candidates.size(); ++i) {
        if (!(values[i] <= b)) continue;
        const size_t at = static_cast<size_t>(of_chain[i] * length + s);
        next_x[at] = std::move(candidates[i]);
        next_g[at] = values[i];
        moved[static_cast<size_t>(of_chain[i])] = true;
        ++moves;
      }
      for (long c = 0; c < chains; ++c) {
        if (moved[static_cast<size_t>(c)]) continue;
        const size_t at = static_cast<size_t>(c * length + s);
        next_x[at] = next_x[at - 1];
        next_g[at] = next_g[at - 1];
      }
    }
    acceptance = static_cast<double>(moves) / static_cast<double>(chains * (length - 1));
    x = std::move(next_x);
    gx = std::move(next_g);
  }
}

SubsetSimulationResult SubsetSimulation(const LimitState& g, int dimension, const SubsetSimulationOptions& options,
                                        NormalStream& random) {
  return SubsetSimulationOfBatches(
      [&](const std::vector<std::vector<double>>& points) {
        std::vector<double> values;
        values.reserve(points.size());
        for (const auto& point : points) values.push_back(g(point));
        return values;
      },
      dimension, options, random);
}

}  // namespace tra::requirements
