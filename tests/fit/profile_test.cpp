// The misfit test, the scaled intervals and the profile-likelihood intervals
// against closed forms, on models given in closed form (fit::Residuals):
//   - a straight line y = a + b t whose sigmas are ten times too small: a
//     MISFIT, intervals scaled by s^2 = chi2 / dof with Student's t;
//   - the same line with the right sigmas: the profile of b (a re-minimised)
//     is exactly the Gauss-Newton interval, b +- 1.96 sqrt((X^T X)^-1_bb);
//   - y = a t with the least-squares a above a's upper bound: the minimum is
//     on the bound, the Gauss-Newton interval runs past it and is not given;
//     the profile's lower end is where chi2(a) = chi2(a_hat) + (a - a_hat)^2 S
//     (S = sum t^2 / sigma^2) rises by 3.84 above its value at the bound,
//     its upper end is the bound itself, and a is not identifiable.
#include <gtest/gtest.h>

#include <cmath>

#include "fit/analysis.hpp"
#include "fit/solve.hpp"

namespace tra::fit {
namespace {

const std::vector<double> kT = {0, 1, 2, 3, 4};
const std::vector<double> kY = {1.1, 2.9, 5.2, 6.8, 9.1};

Parameter Par(const std::string& name, double lo, double hi) {
  Parameter p;
  p.name = name;
  p.options = {name};
  p.lower = lo;
  p.upper = hi;
  return p;
}

// r_i = (a + b t_i - y_i) / sigma (with_offset), or (a t_i - y_i) / sigma.
class LineResiduals : public Residuals {
 public:
  LineResiduals(std::vector<Parameter> parameters, double sigma, bool with_offset)
      : parameters_(std::move(parameters)), sigma_(sigma), with_offset_(with_offset) {}
  const std::vector<Parameter>& parameters() const override { return parameters_; }
  size_t residual_count() const override { return kT.size(); }
  Evaluation Evaluate(const std::vector<double>& x, int) const override {
    Evaluation e;
    e.ok = true;
    e.cost = 0;
    e.signal = 0;
    for (size_t i = 0; i < kT.size(); ++i) {
      const double y = with_offset_ ? x[0] + x[1] * kT[i] : x[0] * kT[i];
      e.simulated.push_back(y);
      e.residuals.push_back((y - kY[i]) / sigma_);
      e.cost += e.residuals.back() * e.residuals.back();
      e.signal += y * y / (sigma_ * sigma_);
    }
    return e;
  }

 private:
  std::vector<Parameter> parameters_;
  double sigma_;
  bool with_offset_;
};

// Least squares of the line: b = Sxy / Sxx, a = ybar - b tbar (tbar = 2, Sxx = 10).
std::vector<double> LineFit() {
  double ybar = 0, sxy = 0;
  for (size_t i = 0; i < 5; ++i) ybar += kY[i] / 5;
  for (size_t i = 0; i < 5; ++i) sxy += (kT[i] - 2) * (kY[i] - ybar);
  return {ybar - 2 * (sxy / 10), sxy / 10};
}

Analysis AnalyseAt(const Residuals& r, const std::vector<double>& x, const FitOptions& o) {
  const Evaluation at = r.Evaluate(x, 1);
  const Jacobian j = ComputeJacobian(r, x, at, o, 1);
  return Analyse(r.parameters(), true, x, at, j, o);
}

TEST(Misfit, SigmasTenTimesTooSmallAreAMisfitAndTheIntervalsAreScaledByChi2OverDof) {
  const LineResiduals line({Par("a", -10, 10), Par("b", -10, 10)}, 0.05, true);
  const std::vector<double> x = LineFit();
  FitOptions o;
  const Analysis a = AnalyseAt(line, x, o);
  const double chi2 = line.Evaluate(x, 1).cost;
  ASSERT_EQ(a.dof, 3);
  // chi2 / 3 against the 99.9 % point of chi2_3 / 3 = 16.266 / 3.
  EXPECT_NEAR(a.misfit_threshold, 16.26623619623813 / 3, 1e-9);
  ASSERT_GT(chi2 / 3, a.misfit_threshold) << "the data scatter ten times more than the sigmas say";
  EXPECT_TRUE(a.misfit);
  EXPECT_EQ(a.scale, "scaled");
  EXPECT_NEAR(a.residual_variance, chi2 / 3, 1e-9 * chi2);
  EXPECT_NEAR(a.quantile, 3.182446305284263, 1e-9) << "Student t_3 97.5 %";
  // var b = s^2 sigma^2 / Sxx.
  const double se_b = std::sqrt(chi2 / 3 * 0.05 * 0.05 / 10);
  EXPECT_NEAR(a.parameters[1].std_error, se_b, 1e-6 * se_b);
  EXPECT_NEAR(a.parameters[1].upper95 - x[1], 3.182446305284263 * se_b, 1e-5 * se_b);

  const LineResiduals right({Par("a", -10, 10), Par("b", -10, 10)}, 0.5, true);
  const Analysis fine = AnalyseAt(right, x, o);
  EXPECT_FALSE(fine.misfit);
  EXPECT_EQ(fine.scale, "given");
  EXPECT_EQ(fine.residual_variance, 1.0);
}

TEST(Profile, OfALinearModelIsTheGaussNewtonInterval) {
  const LineResiduals line({Par("a", -10, 10), Par("b", -10, 10)}, 0.5, true);
  const std::vector<double> x = LineFit();
  FitOptions o;
  const Analysis a = AnalyseAt(line, x, o);
  const double chi2 = line.Evaluate(x, 1).cost;
  const Profile p = ProfileParameter(line, x, chi2, 1, kChi2One95, 0.05, o, 1);
  ASSERT_TRUE(p.lower.closed && p.upper.closed);
  const double half = 1.959963984540054 * std::sqrt(0.25 / 10);
  EXPECT_NEAR(a.parameters[1].gn_lower95, x[1] - half, 1e-9);
  EXPECT_NEAR(p.lower.limit, x[1] - half, 1e-4 * half);
  EXPECT_NEAR(p.upper.limit, x[1] + half, 1e-4 * half);
}

TEST(Profile, AParameterOnItsBoundGetsTheProfileIntervalUpToTheBoundAndIsNotIdentifiable) {
  double stt = 0, sty = 0;
  for (size_t i = 0; i < 5; ++i) stt += kT[i] * kT[i], sty += kT[i] * kY[i];
  const double a_hat = sty / stt, bound = 2.2, s = stt / 0.25;
  ASSERT_GT(a_hat, bound + 0.1);
  const LineResiduals line({Par("a", 0, bound)}, 0.5, false);
  FitOptions o;
  const StartResult fit = LocalFit(line, {1.0}, o, 1);
  ASSERT_NEAR(fit.x[0], bound, 1e-9) << "the minimum is on the bound";
  const Evaluation at = line.Evaluate(fit.x, 1);
  Analysis a = Analyse(line.parameters(), true, fit.x, at, ComputeJacobian(line, fit.x, at, o, 1), o);
  ASSERT_FALSE(a.misfit);
  EXPECT_GT(a.parameters[0].gn_upper95, bound) << "the Gauss-Newton interval runs past the bound";
  CheckIntervals(line, fit.x, at, o, 1, a);
  const ParameterStats& p = a.parameters[0];
  EXPECT_EQ(p.method, "profile");
  EXPECT_EQ(p.profile.trigger, "on its upper bound");
  // chi2(a) - chi2(bound) = S ((a - a_hat)^2 - (bound - a_hat)^2) = 3.84.
  const double lower = a_hat - std::sqrt((bound - a_hat) * (bound - a_hat) + kChi2One95 / s);
  EXPECT_NEAR(p.lower95, lower, 1e-4);
  EXPECT_GT(std::fabs(p.gn_lower95 - lower), 0.05) << "the Gauss-Newton interval differs from the profile";
  EXPECT_EQ(p.upper95, bound) << "no interval running past the bound";
  EXPECT_TRUE(p.profile.lower.closed);
  EXPECT_FALSE(p.profile.upper.closed);
  EXPECT_FALSE(p.identifiable);
  EXPECT_NE(p.reason.find("upper bound"), std::string::npos) << p.reason;
}

}  // namespace
}  // namespace tra::fit
