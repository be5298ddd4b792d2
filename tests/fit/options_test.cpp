// The [fit] options: the defaults validate, every option of the table has a
// unit and help and reads back its value, the rules name the option, and the
// open-ended families are declared for --help (tests/cli/help_test.cpp).
#include "fit/options.hpp"

#include <gtest/gtest.h>

namespace tra::fit {
namespace {

std::string Broken(void (*change)(FitOptions&)) {
  FitOptions o;
  change(o);
  try {
    o.Validate();
  } catch (const config::InvalidOption& e) {
    return e.what();
  }
  return "";
}

TEST(FitOptions, DefaultsValidate) {
  const FitOptions o;
  EXPECT_NO_THROW(o.Validate());
  EXPECT_EQ(o.algorithm, "LN_BOBYQA");
  EXPECT_EQ(o.starts, 4) << "several starts by default (README, tra fit: the trade-off measured)";
  EXPECT_EQ(o.jacobian_step, 1e-5);
  EXPECT_EQ(o.svd_tol, 1e-6);
}

TEST(FitOptions, EveryOptionHasUnitHelpAndReadsBack) {
  FitOptions o;
  for (const auto& opt : FitTable().options()) {
    SCOPED_TRACE(opt.name);
    EXPECT_EQ(opt.name.rfind("fit.", 0), 0u);
    EXPECT_FALSE(opt.unit.empty());
    EXPECT_FALSE(opt.help.empty());
    FitOptions copy;
    opt.set(copy, opt.get(o));
    EXPECT_EQ(opt.get(copy), opt.get(o));
  }
  FitTable().Set(o, "fit.params", "mass.J_m, mass.mu_k+mass.mu_s");
  EXPECT_EQ(o.params, (std::vector<std::string>{"mass.J_m", "mass.mu_k+mass.mu_s"}));
  FitTable().Set(o, "fit.starts", "8");
  EXPECT_EQ(o.starts, 8);
  EXPECT_EQ(FitTable().Find("fit.data")->path, config::PathKind::kFile);
  EXPECT_EQ(FitTable().Find("fit.cases")->path, config::PathKind::kFileList);
}

TEST(FitOptions, RulesNameTheOption) {
  EXPECT_EQ(Broken([](FitOptions& o) { o.starts = 0; }), "fit.starts must be >= 1, is 0");
  EXPECT_EQ(Broken([](FitOptions& o) { o.algorithm = "GN_DIRECT"; }),
            "fit.algorithm must be one of LN_BOBYQA, LN_COBYLA, LN_NELDERMEAD, LN_SBPLX, LN_NEWUOA_BOUND, "
            "levenberg-marquardt, is "
            "'GN_DIRECT'");
  EXPECT_EQ(Broken([](FitOptions& o) { o.jacobian_step = 0; }), "fit.jacobian_step must be > 0, is 0");
  EXPECT_EQ(Broken([](FitOptions& o) {
              o.xtol = 0;
              o.ftol_rel = 0;
            }),
            "fit.xtol and fit.ftol_rel are both 0: only fit.max_evals would stop a fit; give one of them");
}

}  // namespace
}  // namespace tra::fit
