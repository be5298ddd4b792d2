// The --help text of the options (src/cli/help.cpp): every option of the
// [fit] table and every open-ended [fit] family is listed.
#include "cli/help.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "fit/options.hpp"

namespace tra::cli {
namespace {

using fit::Family;
using fit::FitFamilyHelp;
using fit::FitTable;

TEST(FitOptions, HelpListsTheTableAndTheFamilies) {
  std::ostringstream s;
  s << DescribeFitOptions();
  for (const auto& opt : FitTable().options()) EXPECT_NE(s.str().find("--" + opt.name), std::string::npos) << opt.name;
  for (const Family& f : FitFamilyHelp()) EXPECT_NE(s.str().find("--" + f.pattern), std::string::npos) << f.pattern;
  EXPECT_NE(s.str().find("peak_error_pct"), std::string::npos);
}

}  // namespace
}  // namespace tra::cli
