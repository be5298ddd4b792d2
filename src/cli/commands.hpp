// The subcommands of the `tra` executable, callable in-process (tests).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace tra::cli {

/// Exit codes.
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;  ///< an unexpected error (I/O after validation, a bug)
constexpr int kExitUsage = 2;    ///< bad input: option, value, study file, noise file, output folder
constexpr int kExitSolver = 3;   ///< the integrator failed; the partial trajectory is kept

/// Runs `tra ARGS...` (args[0] is the subcommand).
int Run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

int Simulate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int Reproduce(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
/// `tra optimize`: gain optimisation with NLopt (src/cli/optimize_command.cpp).
int Optimize(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
/// `tra pareto`: the RMSE-effort front of both controllers (src/cli/optimize_command.cpp).
int Pareto(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
/// `tra montecarlo`: robustness Monte Carlo on threads and MPI ranks (cli/montecarlo_command.cpp).
int Montecarlo(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace tra::cli
