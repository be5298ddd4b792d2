#include "montecarlo/distribution.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <boost/math/special_functions/erf.hpp>

#include "model/options.hpp"
#include "base/text.hpp"

namespace tra::montecarlo {
namespace {

constexpr double kSqrt2 = 1.41421356237309504880;
constexpr double kInvSqrt2Pi = 0.39894228040143267794;

double NormalPdf(double x) { return kInvSqrt2Pi * std::exp(-0.5 * x * x); }
// Upper tail Q(x) = 1 - Phi(x), accurate for large x.
double NormalUpper(double x) { return 0.5 * std::erfc(x / kSqrt2); }

const char* KindName(Distribution::Kind kind) {
  switch (kind) {
    case Distribution::Kind::kUniform: return "uniform";
    case Distribution::Kind::kNormal: return "normal";
    case Distribution::Kind::kTruncNormal: return "truncnormal";
    case Distribution::Kind::kLogNormal: return "lognormal";
    case Distribution::Kind::kChoice: return "choice";
  }
  return "?";
}

// Truncation bounds of truncnormal in standard units.
struct Standardised {
  double alpha, beta;
};
Standardised Bounds(const std::vector<double>& p) { return {(p[2] - p[0]) / p[1], (p[3] - p[0]) / p[1]}; }

}  // namespace

double NormalCdf(double x) { return 0.5 * std::erfc(-x / kSqrt2); }

double NormalQuantile(double u) {
  if (!(u > 0.0 && u < 1.0)) throw std::domain_error("NormalQuantile needs 0 < u < 1");
  // Phi^-1(u) = -sqrt(2) erfc^-1(2u); for u > 1/2 use the symmetric form so
  // that 1 - u keeps its digits.
  if (u > 0.5) return kSqrt2 * boost::math::erfc_inv(2.0 * (1.0 - u));
  return -kSqrt2 * boost::math::erfc_inv(2.0 * u);
}

Distribution Distribution::Parse(const std::string& raw) {
  const std::string text = Trim(raw);
  const size_t open = text.find('(');
  if (open == std::string::npos || text.back() != ')')
    throw std::invalid_argument("expected NAME(ARGS) with NAME one of uniform, normal, truncnormal, lognormal, "
                                "choice, found '" + text + "'");
  const std::string name = Trim(text.substr(0, open));
  const std::string inner = text.substr(open + 1, text.size() - open - 2);
  std::vector<std::string> args;
  if (!Trim(inner).empty()) {
    size_t start = 0;
    while (true) {
      const size_t comma = inner.find(',', start);
      args.push_back(Trim(inner.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  Distribution d;
  size_t expected = 0;
  if (name == "uniform") {
    d.kind_ = Kind::kUniform;
    expected = 2;
  } else if (name == "normal") {
    d.kind_ = Kind::kNormal;
    expected = 2;
  } else if (name == "truncnormal") {
    d.kind_ = Kind::kTruncNormal;
    expected = 4;
  } else if (name == "lognormal") {
    d.kind_ = Kind::kLogNormal;
    expected = 2;
  } else if (name == "choice") {
    d.kind_ = Kind::kChoice;
  } else {
    throw std::invalid_argument("unknown distribution '" + name +
                                "' (one of uniform, normal, truncnormal, lognormal, choice)");
  }
  if (d.kind_ == Kind::kChoice) {
    if (args.empty()) throw std::invalid_argument("choice(v1, v2, ...) needs at least one value");
    for (size_t i = 0; i < args.size(); ++i)
      if (args[i].empty())
        throw std::invalid_argument("choice(...): value " + std::to_string(i + 1) + " is empty");
    d.choices_ = args;
    return d;
  }
  static const char* kSignatures[] = {"uniform(a, b)", "normal(mu, sigma)", "truncnormal(mu, sigma, a, b)",
                                      "lognormal(mu, sigma)"};
  const std::string signature = kSignatures[static_cast<int>(d.kind_)];
  if (args.size() != expected)
    throw std::invalid_argument(signature + " takes " + std::to_string(expected) + " numbers, found " +
                                std::to_string(args.size()) + " in '" + text + "'");
  for (size_t i = 0; i < args.size(); ++i) d.parameters_.push_back(ParseDouble(signature + " argument " + std::to_string(i + 1), args[i]));
  const auto& p = d.parameters_;
  auto fail = [&](const std::string& rule) {
    throw std::invalid_argument(signature + " needs " + rule + ", has '" + text + "'");
  };
  switch (d.kind_) {
    case Kind::kUniform:
      if (!(p[0] < p[1])) fail("a < b");
      break;
    case Kind::kNormal:
    case Kind::kLogNormal:
      if (!(p[1] > 0)) fail("sigma > 0");
      break;
    case Kind::kTruncNormal: {
      if (!(p[1] > 0)) fail("sigma > 0");
      if (!(p[2] < p[3])) fail("a < b");
      const Standardised s = Bounds(p);
      const double mass = s.alpha > 0 ? NormalUpper(s.alpha) - NormalUpper(s.beta) : NormalCdf(s.beta) - NormalCdf(s.alpha);
      if (!(mass > 1e-300)) fail("[a, b] to hold some probability of N(mu, sigma^2)");
      break;
    }
    case Kind::kChoice: break;
  }
  return d;
}

double Distribution::Quantile(double u) const {
  if (!(u > 0.0 && u < 1.0)) throw std::domain_error("Distribution::Quantile needs 0 < u < 1");
  const auto& p = parameters_;
  switch (kind_) {
    case Kind::kUniform: return std::min(p[1], p[0] + (p[1] - p[0]) * u);
    case Kind::kNormal: return p[0] + p[1] * NormalQuantile(u);
    case Kind::kLogNormal: return std::exp(p[0] + p[1] * NormalQuantile(u));
    case Kind::kTruncNormal: {
      // Inverse CDF of the truncated law, computed on the side of the mean
      // where the bounds are, so that tail probabilities keep their digits.
      const Standardised s = Bounds(p);
      double z;
      if (s.alpha > 0) {
        const double qa = NormalUpper(s.alpha), qb = NormalUpper(s.beta);
        const double q = qa - u * (qa - qb);
        z = -NormalQuantile(q);
      } else {
        const double pa = NormalCdf(s.alpha), pb = NormalCdf(s.beta);
        const double pu = pa + u * (pb - pa);
        z = NormalQuantile(std::min(std::max(pu, 1e-300), 1.0 - 1e-16));
      }
      return std::min(p[3], std::max(p[2], p[0] + p[1] * z));
    }
    case Kind::kChoice: break;
  }
  throw std::logic_error("Distribution::Quantile called on a choice");
}

std::size_t Distribution::ChoiceIndex(double u) const {
  if (kind_ != Kind::kChoice) throw std::logic_error("Distribution::ChoiceIndex called on a continuous law");
  const std::size_t n = choices_.size();
  const auto index = static_cast<std::size_t>(u * static_cast<double>(n));
  return std::min(index, n - 1);
}

double Distribution::Cdf(double x) const {
  const auto& p = parameters_;
  switch (kind_) {
    case Kind::kUniform: return x <= p[0] ? 0.0 : (x >= p[1] ? 1.0 : (x - p[0]) / (p[1] - p[0]));
    case Kind::kNormal: return NormalCdf((x - p[0]) / p[1]);
    case Kind::kLogNormal: return x <= 0 ? 0.0 : NormalCdf((std::log(x) - p[0]) / p[1]);
    case Kind::kTruncNormal: {
      if (x <= p[2]) return 0.0;
      if (x >= p[3]) return 1.0;
      const Standardised s = Bounds(p);
      const double z = (x - p[0]) / p[1];
      if (s.alpha > 0) {
        const double qa = NormalUpper(s.alpha), qb = NormalUpper(s.beta);
        return (qa - NormalUpper(z)) / (qa - qb);
      }
      const double pa = NormalCdf(s.alpha), pb = NormalCdf(s.beta);
      return (NormalCdf(z) - pa) / (pb - pa);
    }
    case Kind::kChoice: break;
  }
  throw std::logic_error("Distribution::Cdf called on a choice");
}

std::pair<double, double> Distribution::Support() const {
  const auto& p = parameters_;
  const double inf = std::numeric_limits<double>::infinity();
  switch (kind_) {
    case Kind::kUniform: return {p[0], p[1]};
    case Kind::kNormal: return {-inf, inf};
    case Kind::kLogNormal: return {0.0, inf};
    case Kind::kTruncNormal: return {p[2], p[3]};
    case Kind::kChoice: break;
  }
  throw std::logic_error("Distribution::Support called on a choice");
}

double Distribution::Mean() const {
  const auto& p = parameters_;
  switch (kind_) {
    case Kind::kUniform: return 0.5 * (p[0] + p[1]);
    case Kind::kNormal: return p[0];
    case Kind::kLogNormal: return std::exp(p[0] + 0.5 * p[1] * p[1]);
    case Kind::kTruncNormal: {
      const Standardised s = Bounds(p);
      const double z = s.alpha > 0 ? NormalUpper(s.alpha) - NormalUpper(s.beta) : NormalCdf(s.beta) - NormalCdf(s.alpha);
      return p[0] + p[1] * (NormalPdf(s.alpha) - NormalPdf(s.beta)) / z;
    }
    case Kind::kChoice: break;
  }
  throw std::logic_error("Distribution::Mean called on a choice");
}

double Distribution::Variance() const {
  const auto& p = parameters_;
  switch (kind_) {
    case Kind::kUniform: return (p[1] - p[0]) * (p[1] - p[0]) / 12.0;
    case Kind::kNormal: return p[1] * p[1];
    case Kind::kLogNormal: return std::expm1(p[1] * p[1]) * std::exp(2 * p[0] + p[1] * p[1]);
    case Kind::kTruncNormal: {
      const Standardised s = Bounds(p);
      const double z = s.alpha > 0 ? NormalUpper(s.alpha) - NormalUpper(s.beta) : NormalCdf(s.beta) - NormalCdf(s.alpha);
      const double da = NormalPdf(s.alpha), db = NormalPdf(s.beta);
      const double r = (da - db) / z;
      return p[1] * p[1] * (1.0 + (s.alpha * da - s.beta * db) / z - r * r);
    }
    case Kind::kChoice: break;
  }
  throw std::logic_error("Distribution::Variance called on a choice");
}

std::string Distribution::ToString() const {
  std::string s = std::string(KindName(kind_)) + "(";
  if (kind_ == Kind::kChoice) {
    for (size_t i = 0; i < choices_.size(); ++i) s += (i ? ", " : "") + choices_[i];
  } else {
    for (size_t i = 0; i < parameters_.size(); ++i) s += (i ? ", " : "") + FormatDouble(parameters_[i]);
  }
  return s + ")";
}

}  // namespace tra::montecarlo
