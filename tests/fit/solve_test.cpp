// The start points of a multi-start fit and one local fit: the study's
// values first, then the Sobol points of the box in the textbook order
// (centre, then (3/4, 1/4), (1/4, 3/4), ...), and a local fit that reaches
// the minimum of a model whose output is linear in its parameter.
#include "fit/solve.hpp"

#include <gtest/gtest.h>

#include "model/options.hpp"

namespace tra::fit {
namespace {

Parameter Par(const std::string& name, double start, double lo, double hi) {
  Parameter p;
  p.name = name;
  p.options = {name};
  p.start = start;
  p.lower = lo;
  p.upper = hi;
  return p;
}

TEST(StartPoints, TheStudysValuesThenSobolPointsOfTheBox) {
  Problem problem;
  problem.parameters = {Par("a", 1, 0, 4), Par("b", -1, -2, 2)};
  const auto starts = StartPoints(problem, 4);
  ASSERT_EQ(starts.size(), 4u);
  EXPECT_EQ(starts[0], (std::vector<double>{1, -1}));
  // Textbook Sobol points 1..3 in two dimensions (direction numbers 1/2, 1/4
  // and 1/2, 3/4): (1/2, 1/2), (3/4, 1/4), (1/4, 3/4).
  EXPECT_EQ(starts[1], (std::vector<double>{2, 0}));
  EXPECT_EQ(starts[2], (std::vector<double>{3, -1}));
  EXPECT_EQ(starts[3], (std::vector<double>{1, 1}));
  EXPECT_EQ(StartPoints(problem, 1).size(), 1u);
}

// phi_ref of a constant reference is value_deg in rad: a fit of
// reference.value_deg to phi_ref data at -3 deg must land on -3 from either side.
TEST(LocalFit, ReachesTheMinimumOfALinearModel) {
  Problem problem;
  DataSet d;
  d.path = "mem";
  d.t = {0.0, 0.5, 1.0};
  d.lines = {0, 0, 0};
  d.columns = {{FindColumn("phi_ref"), std::vector<double>(3, DegToRad(-3.0)), 3}};
  problem.data = d;
  problem.column_sigma = {1e-3};
  problem.column_sigma_given = {true};
  RunModel run;
  run.name = "study";
  SetOption(run.base, "sim.t_end", "1");
  SetOption(run.base, "sim.method", "dopri5");
  run.compare_data = true;
  problem.runs = {run};
  problem.parameters = {Par("reference.value_deg", -5, -10, 10)};
  SimulatorPool pool;
  const Evaluator evaluator(problem, {}, pool);
  FitOptions o;
  for (double x0 : {-9.0, 7.0}) {
    const StartResult r = LocalFit(evaluator, {x0}, o);
    ASSERT_TRUE(r.start_ok) << r.message;
    EXPECT_NEAR(r.x[0], -3.0, 1e-5) << "from " << x0 << ", " << r.stop;
    EXPECT_LT(r.cost, 1e-6);
    EXPECT_GT(r.start_cost, r.cost);
    EXPECT_FALSE(r.stop.empty());
  }
}

}  // namespace
}  // namespace tra::fit
