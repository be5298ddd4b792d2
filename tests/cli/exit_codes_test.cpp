// The one exit-code map (src/cli/exit_codes.cpp): each kind of failure with
// its code and message; an invalid_argument that reaches the top is a bug.
#include "cli/exit_codes.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>

#include "base/errors.hpp"

namespace tra::cli {
namespace {

template <class E>
std::pair<int, std::string> Report(const E& e) {
  std::ostringstream err;
  int code = -1;
  try {
    throw e;
  } catch (...) {
    code = ReportFailure("demo", err);
  }
  return {code, err.str()};
}

TEST(ExitCodes, EachKindHasItsCodeAndMessage) {
  EXPECT_EQ(Report(UsageError("x must be > 0")), std::make_pair(kExitUsage, std::string("tra demo: error: x must be > 0\n")));
  EXPECT_EQ(Report(SimulationFailure("a simulation failed: z")),
            std::make_pair(kExitSolver, std::string("tra demo: a simulation failed: z\n")));
  EXPECT_EQ(Report(ToolError("gnuplot is missing", "or pass --no-figures")),
            std::make_pair(kExitFailure, std::string("tra demo: gnuplot is missing (or pass --no-figures)\n")));
  EXPECT_EQ(Report(std::runtime_error("cannot write f")),
            std::make_pair(kExitFailure, std::string("tra demo: cannot write f\n")));
}

TEST(ExitCodes, AnInvalidArgumentAtTheTopIsAnInternalError) {
  const auto [code, message] = Report(std::invalid_argument("Objective: wrong number of gains"));
  EXPECT_EQ(code, kExitInternal);
  EXPECT_NE(message.find("internal error (a bug in tra): Objective: wrong number of gains"), std::string::npos) << message;
  EXPECT_NE(message.find("please report it"), std::string::npos) << message;
  EXPECT_NE(kExitInternal, kExitUsage);
  EXPECT_EQ(Report(std::logic_error("x")).first, kExitInternal);
  EXPECT_EQ(Report(42).first, kExitInternal);
}

TEST(ExitCodes, AsUsageTurnsARuleIntoAUsageError) {
  try {
    AsUsage("--x: ", []() -> int { throw std::invalid_argument("must be 1"); });
    ADD_FAILURE();
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), "--x: must be 1");
  }
  EXPECT_EQ(AsUsage("", [] { return 3; }), 3);
}

}  // namespace
}  // namespace tra::cli
