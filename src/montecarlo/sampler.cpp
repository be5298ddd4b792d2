#include "montecarlo/sampler.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <boost/random/sobol.hpp>

#include "montecarlo/sobol.hpp"

namespace tra::montecarlo {

const std::vector<std::pair<std::string, Sampling>>& SamplingChoices() {
  static const std::vector<std::pair<std::string, Sampling>> choices = {
      {"random", Sampling::kRandom}, {"lhs", Sampling::kLhs}, {"sobol", Sampling::kSobol}};
  return choices;
}

const char* SamplingName(Sampling sampling) {
  for (const auto& [name, value] : SamplingChoices())
    if (value == sampling) return name.c_str();
  return "?";
}

Sampling ParseSampling(const std::string& name) {
  std::string names;
  for (const auto& [text, value] : SamplingChoices()) {
    if (name == text) return value;
    names += (names.empty() ? "" : "|") + text;
  }
  throw std::invalid_argument("must be one of " + names + ", is '" + name + "'");
}

void SobolPoint(std::uint64_t i, std::size_t d, std::uint64_t* out) {
  if (d == 0) return;
  if (i == 0) {
    std::fill(out, out + d, std::uint64_t{0});
    return;
  }
  boost::random::sobol engine(d);
  // seed(i - 1) places the engine so that its next vector is its element
  // i - 1, the Gray-code state of textbook point i.
  engine.seed(i - 1);
  for (std::size_t j = 0; j < d; ++j) out[j] = engine();
}

Sampler::Sampler(Sampling sampling, std::uint64_t seed, std::uint64_t runs, std::size_t dimensions, Design design)
    : sampling_(sampling), seed_(seed), runs_(runs), dimensions_(dimensions) {
  if (runs == 0) throw std::invalid_argument("Sampler: runs must be >= 1");
  if (design == Design::kSaltelli) {
    const std::uint64_t per_base = dimensions + 2;
    if (runs % per_base != 0 || runs / per_base < 2)
      throw std::invalid_argument("mc.sensitivity=sobol needs mc.runs = N (k + 2) with N >= 2 base samples and k = " +
                                  std::to_string(dimensions) + " uncertain inputs, e.g. " +
                                  std::to_string(1024 * per_base) + " for N = 1024; is " + std::to_string(runs));
    base_ = std::make_shared<const Sampler>(sampling, seed, runs / per_base, 2 * dimensions);
    return;
  }
  if (sampling == Sampling::kLhs) {
    const std::uint64_t key = Derive(seed, kTagLhs);
    for (std::size_t j = 0; j < dimensions; ++j) permutations_.emplace_back(runs, Derive(key, j));
  }
  if (sampling == Sampling::kSobol) {
    if (dimensions > boost::random::default_sobol_table::max_dimension)
      throw std::invalid_argument("mc.sampling=sobol supports at most " +
                                  std::to_string(boost::random::default_sobol_table::max_dimension) + " uncertain inputs");
    const std::uint64_t key = Derive(seed, kTagSobol);
    for (std::size_t j = 0; j < dimensions; ++j) shifts_.push_back(Derive(key, j));
  }
}

void Sampler::Point(std::uint64_t i, double* u) const {
  if (i >= runs_) throw std::out_of_range("Sampler::Point: run index out of range");
  if (base_) {
    const std::uint64_t per_base = dimensions_ + 2;
    std::vector<double> base(2 * dimensions_);
    base_->Point(i / per_base, base.data());
    SaltelliPoint(base.data(), dimensions_, static_cast<std::size_t>(i % per_base), u);
    return;
  }
  switch (sampling_) {
    case Sampling::kRandom: {
      const std::uint64_t key = Derive(Derive(seed_, kTagSample), i);
      for (std::size_t j = 0; j < dimensions_; ++j) u[j] = Unit(Derive(key, j));
      return;
    }
    case Sampling::kLhs: {
      const std::uint64_t key = Derive(Derive(seed_, kTagLhsJitter), i);
      const double n = static_cast<double>(runs_);
      for (std::size_t j = 0; j < dimensions_; ++j) {
        const double stratum = static_cast<double>(permutations_[j](i));
        const double v = (stratum + Unit(Derive(key, j))) / n;
        // (k + v) / n is above 0, but for k = n - 1 it can round up to 1.
        u[j] = v < 1.0 ? v : 1.0 - 0x1p-53;
      }
      return;
    }
    case Sampling::kSobol: {
      std::vector<std::uint64_t> x(dimensions_);
      SobolPoint(i, dimensions_, x.data());
      for (std::size_t j = 0; j < dimensions_; ++j) u[j] = Unit(x[j] ^ shifts_[j]);
      return;
    }
  }
}

std::vector<double> Sampler::Point(std::uint64_t i) const {
  std::vector<double> u(dimensions_);
  Point(i, u.data());
  return u;
}

}  // namespace tra::montecarlo
