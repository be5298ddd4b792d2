// The subcommands of the `tra` executable: one table of {name, summary,
// run}, callable in-process (the tests run them so).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "cli/exit_codes.hpp"

namespace tra::cli {

/// A subcommand: `tra NAME ARGS...` calls run(ARGS, out, err), which returns
/// the exit code; a failure it throws is reported by ReportFailure.
struct Command {
  const char* name;
  const char* summary;  ///< one line for `tra --help`
  int (*run)(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
};

/// Every subcommand, in the order `tra --help` lists them.
const std::vector<Command>& Commands();

/// Runs `tra ARGS...` (args[0] is the subcommand).
int Run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

int Simulate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int Reproduce(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int Optimize(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int Pareto(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int Montecarlo(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int Fit(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int Linearize(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int Worstcase(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

/// The folder of the built-in studies (case1.ini, case2.ini, robustness.ini):
/// $TRA_STUDIES_DIR if set; else ./studies if it holds them (a checkout);
/// else PREFIX/share/tra/studies beside an installed PREFIX/bin/tra; else
/// the source tree's studies/ beside a build's BUILD/src/tra.
std::string StudiesDir();

/// A folder StudiesDir() takes when none of its own holds the studies (the
/// Python module names the one beside it: its process is python, not tra).
void SetStudiesFallback(const std::string& dir);

}  // namespace tra::cli
