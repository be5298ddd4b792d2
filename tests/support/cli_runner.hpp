// Runs `tra ARGS` in the test's own process (tra::cli::Run, the same entry
// point as the executable) and keeps its exit code and both output streams.
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "cli/commands.hpp"

namespace tra::testing {

struct CliOutcome {
  int code = -1;
  std::string out, err;
};

inline CliOutcome Tra(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  CliOutcome o;
  o.code = tra::cli::Run(args, out, err);
  o.out = out.str();
  o.err = err.str();
  return o;
}

}  // namespace tra::testing
