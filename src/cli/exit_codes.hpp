// The exit codes of every command, and the one place that turns a failure
// into a message and a code (src/base/errors.hpp lists the kinds).
#pragma once

#include <ostream>
#include <string>

namespace tra::cli {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;   ///< I/O after the input was accepted, or an external program (gnuplot)
constexpr int kExitUsage = 2;     ///< bad input: option, value, study file, noise file, output folder
constexpr int kExitSolver = 3;    ///< a simulation failed; what was computed is kept
constexpr int kExitInternal = 70; ///< a bug in tra (EX_SOFTWARE of sysexits.h)

/// Called inside a catch block: prints "tra COMMAND: ..." for the exception
/// being handled and returns its exit code.
int ReportFailure(const std::string& command, std::ostream& err);

}  // namespace tra::cli
