// The statistics at the optimum against closed forms: a straight-line fit
// (whose covariance is textbook algebra), a parameter the residuals do not
// depend on, two that act alike, an interval that crosses a bound, and the
// Jacobian of a model output that is linear in its parameters.
//
// And on models given in closed form (fit::Residuals): the misfit test, the
// scaled intervals and the profile-likelihood intervals:
//   - a straight line y = a + b t whose sigmas are ten times too small: a
//     MISFIT, intervals scaled by s^2 = chi2 / dof with Student's t;
//   - the same line with the right sigmas: the profile of b (a re-minimised)
//     is exactly the Gauss-Newton interval, b +- 1.96 sqrt((X^T X)^-1_bb);
//   - y = a t with the least-squares a above a's upper bound: the minimum is
//     on the bound, the Gauss-Newton interval runs past it and is not given;
//     the profile's lower end is where chi2(a) = chi2(a_hat) + (a - a_hat)^2 S
//     (S = sum t^2 / sigma^2) rises by 3.84 above its value at the bound,
//     its upper end is the bound itself, and a is not identifiable.
#include "fit/analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "fit/solve.hpp"
#include "model/options.hpp"

namespace tra::fit {
namespace {

constexpr double kSigma = 0.5;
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

// r_i = (a + b t_i - y_i) / sigma at (a, b), J = [1, t_i] / sigma, plus extra columns.
struct Line {
  Problem problem;
  Evaluation at;
  Jacobian jacobian;
};

Line MakeLine(double a, double b, const std::vector<std::vector<double>>& extra_columns = {}) {
  Line l;
  l.problem.parameters = {Par("a", -10, 10), Par("b", -10, 10)};
  l.at.ok = true;
  l.at.cost = 0;
  for (size_t i = 0; i < kT.size(); ++i) {
    l.at.residuals.push_back((a + b * kT[i] - kY[i]) / kSigma);
    l.at.cost += l.at.residuals.back() * l.at.residuals.back();
  }
  l.jacobian.matrix = Eigen::MatrixXd(5, 2 + static_cast<long>(extra_columns.size()));
  for (long i = 0; i < 5; ++i) {
    l.jacobian.matrix(i, 0) = 1 / kSigma;
    l.jacobian.matrix(i, 1) = kT[static_cast<size_t>(i)] / kSigma;
    for (size_t c = 0; c < extra_columns.size(); ++c)
      l.jacobian.matrix(i, 2 + static_cast<long>(c)) = extra_columns[c][static_cast<size_t>(i)];
  }
  for (size_t c = 0; c < extra_columns.size(); ++c)
    l.problem.parameters.push_back(Par("extra" + std::to_string(c), -10, 10));
  return l;
}

// Least squares of the line: b = Sxy / Sxx, a = ybar - b tbar (t: 0..4, so tbar = 2, Sxx = 10).
std::pair<double, double> LineFit() {
  double ybar = 0, sxy = 0;
  for (size_t i = 0; i < 5; ++i) ybar += kY[i] / 5;
  for (size_t i = 0; i < 5; ++i) sxy += (kT[i] - 2) * (kY[i] - ybar);
  const double b = sxy / 10;
  return {ybar - 2 * b, b};
}

TEST(Analyse, StraightLineWithGivenSigmaIsTheTextbookCovariance) {
  const auto [a, b] = LineFit();
  const Line l = MakeLine(a, b);
  FitOptions o;
  const Analysis s = Analyse(l.problem.parameters, l.problem.absolute_sigma(), {a, b}, l.at, l.jacobian, o);
  ASSERT_TRUE(s.absolute_sigma) << "no sigma left to default";
  // sigma^2 (X^T X)^-1 with X^T X = [[5, 10], [10, 30]]: var a = 0.25 * 0.6, var b = 0.25 * 0.1, cov = -0.25 * 0.2.
  EXPECT_NEAR(s.parameters[0].std_error, std::sqrt(0.15), 1e-12);
  EXPECT_NEAR(s.parameters[1].std_error, std::sqrt(0.025), 1e-12);
  EXPECT_NEAR(s.covariance[0][1], -0.05, 1e-12);
  EXPECT_NEAR(s.correlation[0][1], -0.05 / std::sqrt(0.15 * 0.025), 1e-12);
  EXPECT_NEAR(s.parameters[1].upper95 - b, 1.959963984540054 * std::sqrt(0.025), 1e-12);
  EXPECT_EQ(s.rank, 2);
  EXPECT_EQ(s.dof, 3);
  EXPECT_TRUE(s.parameters[0].identifiable && s.parameters[1].identifiable);
  // Singular values of X D / sigma, D = diag(20, 20): sqrt of the eigenvalues of 1600 [[5, 10], [10, 30]].
  const double tr = 35, det = 50;
  EXPECT_NEAR(s.singular_values[0], std::sqrt(1600 * (tr + std::sqrt(tr * tr - 4 * det)) / 2), 1e-9);
  EXPECT_NEAR(s.singular_values[1], std::sqrt(1600 * (tr - std::sqrt(tr * tr - 4 * det)) / 2), 1e-9);
}

TEST(Analyse, EstimatedVarianceUsesChi2OverDofAndStudentT) {
  const auto [a, b] = LineFit();
  Line l = MakeLine(a, b);
  Target t;  // one target without a sigma: the variance is estimated
  l.problem.targets.push_back(t);
  FitOptions o;
  const Analysis s = Analyse(l.problem.parameters, l.problem.absolute_sigma(), {a, b}, l.at, l.jacobian, o);
  ASSERT_FALSE(s.absolute_sigma);
  const double s2 = l.at.cost / 3;
  EXPECT_NEAR(s.residual_variance, s2, 1e-15);
  EXPECT_NEAR(s.quantile, 3.182446305284263, 1e-9) << "t(0.975, 3)";
  EXPECT_NEAR(s.parameters[1].std_error, std::sqrt(0.025 * s2), 1e-12);
  EXPECT_NEAR(StudentQuantile975(1), 12.706204736174698, 1e-9);
}

TEST(Analyse, AParameterTheResidualsIgnoreIsFlaggedAndTheOthersKeepTheirIntervals) {
  const auto [a, b] = LineFit();
  const Line l = MakeLine(a, b, {std::vector<double>(5, 0.0)});
  FitOptions o;
  const Analysis s = Analyse(l.problem.parameters, l.problem.absolute_sigma(), {a, b, 3.0}, l.at, l.jacobian, o);
  EXPECT_EQ(s.rank, 2);
  EXPECT_FALSE(s.parameters[2].identifiable);
  EXPECT_NE(s.parameters[2].reason.find("fit.svd_tol"), std::string::npos) << s.parameters[2].reason;
  EXPECT_TRUE(std::isnan(s.parameters[2].lower95)) << "no interval for it";
  EXPECT_TRUE(std::isnan(s.correlation[0][2]));
  EXPECT_NEAR(s.parameters[1].std_error, std::sqrt(0.025), 1e-12) << "the line's own covariance";
  EXPECT_TRUE(std::isinf(s.condition_number));
  EXPECT_FALSE(s.notes.empty());
}

TEST(Analyse, TwoParametersThatActAlikeAreBothFlagged) {
  const auto [a, b] = LineFit();
  std::vector<double> same_as_b;
  for (double t : kT) same_as_b.push_back(t / kSigma * 0.5);  // column of b, scaled: collinear
  const Line l = MakeLine(a, b, {same_as_b});
  FitOptions o;
  const Analysis s = Analyse(l.problem.parameters, l.problem.absolute_sigma(), {a, b, 0.0}, l.at, l.jacobian, o);
  EXPECT_EQ(s.rank, 2);
  EXPECT_FALSE(s.parameters[1].identifiable);
  EXPECT_FALSE(s.parameters[2].identifiable);
}

TEST(Analyse, AGaussNewtonIntervalThatCrossesABoundIsNotReported) {
  const auto [a, b] = LineFit();
  Line l = MakeLine(a, b);
  l.problem.parameters[1].lower = b - 0.2;  // 0.2 < 1.96 * 0.158 = 0.31
  l.problem.parameters[1].upper = b + 1.0;
  FitOptions o;
  const Analysis s = Analyse(l.problem.parameters, l.problem.absolute_sigma(), {a, b}, l.at, l.jacobian, o);
  EXPECT_TRUE(s.parameters[0].identifiable);
  EXPECT_FALSE(s.parameters[1].identifiable);
  EXPECT_NE(s.parameters[1].reason.find("crosses its bounds"), std::string::npos) << s.parameters[1].reason;
  EXPECT_TRUE(std::isnan(s.parameters[1].lower95)) << "no interval that runs past a bound";
  EXPECT_NEAR(s.parameters[1].gn_lower95, b - 1.959963984540054 * std::sqrt(0.025), 1e-12) << "kept for the profile";
}

// phi_ref = offset + amplitude cos(omega t + phase) is linear in offset and
// amplitude: the differences are exact, d/d offset_deg = (pi/180) / sigma,
// d/d amplitude_deg = cos(omega t + phase) (pi/180) / sigma.
TEST(Jacobian, ExactForAnOutputLinearInTheParameters) {
  Problem problem;
  DataSet d;
  d.path = "mem";
  for (int i = 0; i <= 10; ++i) d.t.push_back(0.1 * i);
  d.lines.assign(d.t.size(), 0);
  d.columns = {{FindColumn("phi_ref"), std::vector<double>(d.t.size(), 0.0), static_cast<long>(d.t.size())}};
  problem.data = d;
  problem.column_sigma = {0.01};
  problem.column_sigma_given = {true};
  RunModel run;
  run.name = "study";
  SetOption(run.base, "reference.type", "cosine");
  SetOption(run.base, "reference.phase_deg", "30");
  SetOption(run.base, "sim.t_end", "1");
  SetOption(run.base, "sim.method", "dopri5");
  run.compare_data = true;
  problem.runs = {run};
  problem.parameters = {Par("reference.offset_deg", -2, 2), Par("reference.amplitude_deg", 1, 9)};
  problem.parameters[0].start = 0.5;
  problem.parameters[1].start = 1;  // at its lower bound: a one-sided difference
  SimulatorPool pool;
  const Evaluator evaluator(problem, {}, pool);
  const std::vector<double> x = {0.5, 1.0};
  const Evaluation at = evaluator.Evaluate(x);
  ASSERT_TRUE(at.ok) << at.message;
  FitOptions o;
  const Jacobian j = ComputeJacobian(evaluator, x, at, o, 2);
  EXPECT_EQ(j.schemes, (std::vector<std::string>{"central", "forward"}));
  EXPECT_EQ(j.steps[0], 1e-5 * 0.5) << "h = 1e-5 max(|x|, 0.01 range) = 1e-5 max(0.5, 0.04)";
  EXPECT_EQ(j.steps[1], 1e-5 * 1.0);
  for (size_t i = 0; i < d.t.size(); ++i) {
    const double k = kPi / 180 / 0.01;
    EXPECT_NEAR(j.matrix(static_cast<long>(i), 0), k, 1e-6 * k);
    EXPECT_NEAR(j.matrix(static_cast<long>(i), 1), k * std::cos(d.t[i] + kPi / 6), 1e-6 * k);
  }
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

std::vector<double> LineFitPoint() {
  const auto [a, b] = LineFit();
  return {a, b};
}

Analysis AnalyseAt(const Residuals& r, const std::vector<double>& x, const FitOptions& o) {
  const Evaluation at = r.Evaluate(x, 1);
  const Jacobian j = ComputeJacobian(r, x, at, o, 1);
  return Analyse(r.parameters(), true, x, at, j, o);
}

TEST(Misfit, SigmasTenTimesTooSmallAreAMisfitAndTheIntervalsAreScaledByChi2OverDof) {
  const LineResiduals line({Par("a", -10, 10), Par("b", -10, 10)}, 0.05, true);
  const std::vector<double> x = LineFitPoint();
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
  const std::vector<double> x = LineFitPoint();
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
