// `tra reproduce`: the paper report.
#include <ostream>

#include "cli/commands.hpp"
#include "cli/help.hpp"
#include "cli/command_line.hpp"
#include "paper/reproduce.hpp"

namespace po = boost::program_options;

namespace tra::cli {

int Reproduce(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  paper::ReproduceOptions options;
  po::options_description flags("reproduce options");
  flags.add_options()("help,h", "print this help")(
      "out,o", po::value<std::string>(&options.out_dir)->default_value(options.out_dir)->value_name("DIR"),
      "report folder (created if needed)")(
      "studies", po::value<std::string>(&options.studies_dir)->default_value(StudiesDir())->value_name("DIR"),
      "folder holding case1.ini and case2.ini")(
      "no-figures", po::bool_switch(), "skip the figures (gnuplot is then not needed)")(
      "full-trajectories", po::bool_switch(&options.full_trajectories),
      "also write each run's full trajectory.csv and summary.json under DIR/full/ (git-ignored)")(
      "gnuplot", po::value<std::string>(&options.gnuplot)->default_value(options.gnuplot)->value_name("PROGRAM"),
      "the gnuplot program, looked up on PATH")(
      "jobs,j", po::value<int>(&options.jobs)->default_value(0)->value_name("N"),
      "simulations run at a time (0: one per hardware thread); the results do not depend on it");
  const Invocation inv = ParseArgs(args, flags, {}, /*allow_study=*/false);
  if (inv.Has("help")) {
    out << "usage: tra reproduce [--out DIR] [--studies DIR] [--no-figures] [--full-trajectories]\n\n"
        << "Runs the paper's Case 1 and Case 2 (STUDIES/case1.ini, case2.ini) with the PID and\n"
        << "the AISMC, and the same four runs under each alternative reading of the model;\n"
        << "prints the metrics table and writes the report into DIR: README.md (Table I beside\n"
        << "the paper's, metrics, the differences from the paper and why, robustness of the\n"
        << "conclusions), metrics.csv, robustness.csv, events.csv, data/ (each run's plot data,\n"
        << "decimated to 10 ms, and summary.json) and figures/ (PNG and SVG, drawn by gnuplot).\n"
        << "The same build gives byte-identical Markdown and CSV on every run.\n\n"
        << Visible("reproduce options", flags) << "\n"
        << "Exit codes: 0 ok, 1 gnuplot missing or failed, or I/O error, 2 bad input,\n"
        << "3 a simulation failed (nothing is written then).\n";
    return kExitOk;
  }
  options.figures = !inv.Switch("no-figures");
  AsUsage("", [&] { options.Validate(); });
  paper::Reproduce(options, out, err);
  return kExitOk;
}

}  // namespace tra::cli
