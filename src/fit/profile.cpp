// The Gauss-Newton intervals checked against chi2 along their linearised
// profile, and the profile-likelihood intervals where the check or a bound
// asks for them (src/fit/analysis.hpp states the rules).
#include <algorithm>
#include <cmath>

#include "base/format.hpp"
#include "base/number.hpp"
#include "base/parallel.hpp"
#include "fit/analysis.hpp"
#include "fit/solve.hpp"

namespace tra::fit {
namespace {

// The check's band: chi2 at a Gauss-Newton end rises by between these times the threshold.
constexpr double kQuadraticLow = 0.75, kQuadraticHigh = 4.0 / 3.0;
// Steps of one side of a profile (the step doubles while chi2 rises by less than a quarter of the threshold).
constexpr int kMaxSteps = 14;
// Refinements of a crossing (regula falsi, Illinois, on sqrt(rise): exact in one step for a quadratic profile).
constexpr int kMaxRefinements = 8;
constexpr double kRefineTolerance = 1e-4;  // |sqrt(rise) - sqrt(threshold)| / sqrt(threshold)
// A point this close to a bound (fraction of the range) is on it.
constexpr double kOnBound = 1e-9;

// The residuals with parameter j held at `value`: the others are the parameters.
class Held : public Residuals {
 public:
  Held(const Residuals& full, size_t j, double value) : full_(full), j_(j), value_(value) {
    others_ = full.parameters();
    others_.erase(others_.begin() + static_cast<long>(j));
  }
  const std::vector<Parameter>& parameters() const override { return others_; }
  size_t residual_count() const override { return full_.residual_count(); }
  Evaluation Evaluate(const std::vector<double>& x, int threads) const override {
    return full_.Evaluate(Insert(x), threads);
  }
  // The full derivatives without parameter j's column.
  ResidualDerivatives Differentiate(const std::vector<double>& x) const override {
    ResidualDerivatives d = full_.Differentiate(Insert(x));
    if (!d.ok) return d;
    const size_t p = full_.parameters().size();
    std::vector<double> kept;
    kept.reserve(d.jacobian.size() / p * (p - 1));
    for (size_t k = 0; k < d.jacobian.size(); ++k)
      if (k % p != j_) kept.push_back(d.jacobian[k]);
    d.jacobian = std::move(kept);
    return d;
  }
  std::vector<double> Insert(std::vector<double> x) const {
    x.insert(x.begin() + static_cast<long>(j_), value_);
    return x;
  }
  std::vector<double> Remove(std::vector<double> x) const {
    x.erase(x.begin() + static_cast<long>(j_));
    return x;
  }

 private:
  const Residuals& full_;
  size_t j_;
  double value_;
  std::vector<Parameter> others_;
};

struct Conditional {
  bool ok = false;
  double chi2 = kUnset;
  std::vector<double> x;  // all parameters
  long evaluations = 0;
};

// chi2 minimised over the others with x_j = value, from `from`'s others.
Conditional Minimise(const Residuals& full, size_t j, double value, const std::vector<double>& from,
                     const FitOptions& options) {
  Conditional c;
  const Held held(full, j, value);
  if (full.parameters().size() == 1) {
    const Evaluation e = full.Evaluate({value});
    c.evaluations = 1;
    c.ok = e.ok;
    c.chi2 = e.cost;
    c.x = {value};
    return c;
  }
  FitOptions local = options;
  local.initial_step = std::min(options.initial_step, 0.05);  // a warm start: the others move little
  const StartResult r = LocalFit(held, held.Remove(from), local, 1);
  c.evaluations = r.evaluations;
  c.ok = r.start_ok;
  c.chi2 = r.cost;
  c.x = r.start_ok ? held.Insert(r.x) : from;
  return c;
}

// One side of the profile of parameter j (dir -1: down to the lower bound, +1: up).
struct Side {
  ProfileSide side;
  std::vector<ProfilePoint> points;
  std::vector<double> lowest_x;
  double lowest_chi2 = kUnset;
  long evaluations = 0;
};

class SideMarch {
 public:
  SideMarch(const Residuals& full, const std::vector<double>& x, double chi2_min, size_t j, int dir, double delta,
            double first_step, const FitOptions& options)
      : full_(full), x_(x), chi2_min_(chi2_min), j_(j), dir_(dir), delta_(delta), h0_(first_step), options_(options) {}

  Side Run() {
    const Parameter& par = full_.parameters()[j_];
    const double bound = dir_ < 0 ? par.lower : par.upper;
    const std::string bound_name = dir_ < 0 ? "lower" : "upper";
    double v = x_[j_], rise_v = 0, h = h0_;
    std::vector<double> xv = x_;
    for (int k = 0; k < kMaxSteps; ++k) {
      if (std::fabs(v - bound) <= kOnBound * par.range()) {
        out_.side.limit = bound;
        out_.side.why = "it is at its " + bound_name + " bound " + FormatDouble(bound);
        return out_;
      }
      double next = v + dir_ * h;
      const bool at_bound = (next - bound) * dir_ >= 0;
      if (at_bound) next = bound;
      const Conditional c = Point(next, xv);
      if (!c.ok) {
        out_.side.limit = v;
        out_.side.why = "the model cannot be simulated at " + par.name + " = " + Sig(next, 6);
        return out_;
      }
      const double rise = c.chi2 - chi2_min_;
      if (rise >= delta_) {
        out_.side.limit = Refine(v, rise_v, xv, next, rise, c.x);
        out_.side.closed = true;
        return out_;
      }
      if (at_bound) {
        out_.side.limit = bound;
        out_.side.why = "its profile does not rise by " + Sig(delta_, 4) + " before its " + bound_name +
                        " bound " + FormatDouble(bound);
        return out_;
      }
      v = next;
      rise_v = rise;
      xv = c.x;
      if (rise < delta_ / 4) h *= 2;
    }
    out_.side.limit = v;
    out_.side.why = "its profile does not rise by " + Sig(delta_, 4) + " within " + std::to_string(kMaxSteps) +
                    " steps (to " + Sig(v, 6) + ")";
    return out_;
  }

 private:
  Conditional Point(double value, const std::vector<double>& from) {
    Conditional c = Minimise(full_, j_, value, from, options_);
    out_.evaluations += c.evaluations;
    if (!c.ok) return c;
    out_.points.push_back({value, c.chi2});
    if (!(c.chi2 >= out_.lowest_chi2)) {
      out_.lowest_chi2 = c.chi2;
      out_.lowest_x = c.x;
    }
    return c;
  }

  // The crossing of rise = delta between a (below) and b (at or above), on sqrt(rise).
  double Refine(double a, double rise_a, std::vector<double> xa, double b, double rise_b, std::vector<double> xb) {
    const double target = std::sqrt(delta_);
    double ga = std::sqrt(std::max(rise_a, 0.0)) - target, gb = std::sqrt(std::max(rise_b, 0.0)) - target;
    int stuck = 0;  // Illinois: halve the weight of an end kept twice
    double wa = 1, wb = 1;
    for (int k = 0; k < kMaxRefinements; ++k) {
      const double v = (a * wb * gb - b * wa * ga) / (wb * gb - wa * ga);
      if (!(v > std::min(a, b) && v < std::max(a, b))) break;
      const Conditional c = Point(v, xa);
      if (!c.ok) break;
      const double g = std::sqrt(std::max(c.chi2 - chi2_min_, 0.0)) - target;
      if (std::fabs(g) <= kRefineTolerance * target) return v;
      if (g < 0) {
        a = v, ga = g, xa = c.x, wa = 1;
        wb = stuck < 0 ? wb / 2 : 1;
        stuck = stuck < 0 ? stuck - 1 : -1;
      } else {
        b = v, gb = g, xb = c.x, wb = 1;
        wa = stuck > 0 ? wa / 2 : 1;
        stuck = stuck > 0 ? stuck + 1 : 1;
      }
    }
    return (a * gb - b * ga) / (gb - ga);
  }

  const Residuals& full_;
  const std::vector<double>& x_;
  double chi2_min_;
  size_t j_;
  int dir_;
  double delta_, h0_;
  const FitOptions& options_;
  Side out_;
};

std::string Fraction(double v) { return FormatDouble(std::round(v * 100) / 100); }

// Why parameter j is profiled, or "" when its Gauss-Newton interval stands (path_rise filled).
std::string Trigger(const Parameter& par, double x, ParameterStats& s) {
  if (x - par.lower <= kOnBound * par.range()) return "on its lower bound";
  if (par.upper - x <= kOnBound * par.range()) return "on its upper bound";
  if (!(s.gn_lower95 > par.lower && s.gn_upper95 < par.upper)) return "its Gauss-Newton interval crosses a bound";
  return "";
}

}  // namespace

Profile ProfileParameter(const Residuals& residuals, const std::vector<double>& x, double chi2_min, size_t j,
                         double threshold, double first_step, const FitOptions& options, int threads) {
  Side sides[2];
  ParallelFor(2, threads, [&](long i, int) {
    sides[i] = SideMarch(residuals, x, chi2_min, j, i == 0 ? -1 : 1, threshold, first_step, options).Run();
  });
  Profile prof;
  prof.computed = true;
  prof.points.push_back({x[j], chi2_min});
  prof.lowest_chi2 = chi2_min;
  prof.lowest_x = x;
  for (int i = 0; i < 2; ++i) {
    const Side& side = sides[i];
    (i == 0 ? prof.lower : prof.upper) = side.side;
    prof.points.insert(prof.points.end(), side.points.begin(), side.points.end());
    prof.evaluations += side.evaluations;
    if (side.lowest_chi2 < prof.lowest_chi2) {
      prof.lowest_chi2 = side.lowest_chi2;
      prof.lowest_x = side.lowest_x;
    }
  }
  std::sort(prof.points.begin(), prof.points.end(),
            [](const ProfilePoint& l, const ProfilePoint& r) { return l.value < r.value; });
  return prof;
}

long CheckIntervals(const Residuals& residuals, const std::vector<double>& x, const Evaluation& at,
                    const FitOptions& options, int threads, Analysis& a) {
  if (a.exact) {
    for (ParameterStats& s : a.parameters)
      if (s.method == "gauss-newton") s.method = "gauss-newton, exact data";
    return 0;
  }
  const std::vector<Parameter>& parameters = residuals.parameters();
  const size_t p = parameters.size();
  std::vector<std::string> triggers(p);
  // The Gauss-Newton ends along the linearised profile x + d C_j / C_jj, d = -+ half-width.
  std::vector<std::vector<double>> points;
  std::vector<size_t> owner;
  for (size_t j = 0; j < p; ++j) {
    ParameterStats& s = a.parameters[j];
    if (s.null_direction) triggers[j] = "it lies along a vanishing singular value";
    if (!std::isfinite(s.std_error) || !(s.std_error > 0)) continue;
    triggers[j] = Trigger(parameters[j], x[j], s);
    if (!triggers[j].empty()) continue;
    const long jj = static_cast<long>(j);
    const double cjj = a.gauss_newton_covariance(jj, jj);
    for (double d : {s.gn_lower95 - x[j], s.gn_upper95 - x[j]}) {
      std::vector<double> y = x;
      bool inside = true;
      for (size_t k = 0; k < p; ++k) {
        y[k] = x[k] + d * a.gauss_newton_covariance(static_cast<long>(k), jj) / cjj;
        inside = inside && y[k] >= parameters[k].lower && y[k] <= parameters[k].upper;
      }
      y[j] = x[j] + d;
      if (!inside) triggers[j] = "its linearised profile leaves the box";
      points.push_back(y);
      owner.push_back(j);
    }
  }
  long evaluations = 0;
  for (size_t i = 0; i < points.size(); ++i) evaluations += triggers[owner[i]].empty();
  std::vector<Evaluation> values(points.size());
  ParallelFor(static_cast<long>(points.size()), threads, [&](long i, int) {
    const size_t j = owner[static_cast<size_t>(i)];
    if (triggers[j].empty()) values[static_cast<size_t>(i)] = residuals.Evaluate(points[static_cast<size_t>(i)]);
  });
  for (size_t i = 0; i < points.size(); ++i) {
    const size_t j = owner[i];
    if (!triggers[j].empty()) continue;
    if (!values[i].ok) {
      triggers[j] = "the model cannot be simulated at an end of its Gauss-Newton interval";
      continue;
    }
    a.parameters[j].path_rise.push_back((values[i].cost - at.cost) / a.threshold);
  }
  for (size_t j = 0; j < p; ++j) {
    const std::vector<double>& r = a.parameters[j].path_rise;
    if (!triggers[j].empty() || r.size() != 2) continue;
    if (r[0] < kQuadraticLow || r[0] > kQuadraticHigh || r[1] < kQuadraticLow || r[1] > kQuadraticHigh)
      triggers[j] = "far from quadratic: at the ends of its Gauss-Newton interval chi2 rises by " + Fraction(r[0]) +
                    " and " + Fraction(r[1]) + " times the threshold";
  }

  // The profiles, one parameter at a time (each runs its two sides at once).
  for (size_t j = 0; j < p; ++j) {
    ParameterStats& s = a.parameters[j];
    if (triggers[j].empty()) {
      if (s.method == "gauss-newton") s.identifiable = true;
      continue;
    }
    const double range = parameters[j].range(), gn = s.gn_upper95 - s.gn_lower95;
    const double first = std::isfinite(gn) ? std::clamp(gn / 6, 1e-6 * range, range / 8) : range / 8;
    s.profile = ProfileParameter(residuals, x, at.cost, j, a.threshold, first, options, threads);
    evaluations += s.profile.evaluations;
    Profile& prof = s.profile;
    prof.trigger = triggers[j];
    s.method = "profile";
    s.lower95 = prof.lower.limit;
    s.upper95 = prof.upper.limit;
    s.identifiable = prof.lower.closed && prof.upper.closed && !s.null_direction;
    if (!s.null_direction) s.reason.clear();
    if (!prof.lower.closed) s.reason += (s.reason.empty() ? "" : "; ") + prof.lower.why;
    if (!prof.upper.closed) s.reason += (s.reason.empty() ? "" : "; ") + prof.upper.why;
    if (prof.lowest_chi2 < at.cost - 1e-3 * a.threshold)
      a.notes.push_back("the profile of " + parameters[j].name + " meets chi2 = " + Significant(prof.lowest_chi2, 6) +
                        " below this point's " + Significant(at.cost, 6) + " (at " + parameters[j].name + " = " +
                        Significant(prof.lowest_x[j], 6) + "): the local fit stopped short of a minimum");
  }
  return evaluations;
}

void MarkUnchecked(Analysis& a) {
  for (ParameterStats& s : a.parameters)
    if (s.method == "gauss-newton") s.method = "gauss-newton, unchecked";
}

}  // namespace tra::fit
