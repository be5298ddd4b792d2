// `tra fit`: model parameters fitted by weighted least squares to a
// measured trajectory or to metric targets; --coverage checks the 95 %
// intervals on synthetic data.
#include <ostream>

#include "base/errors.hpp"
#include "base/files.hpp"
#include "base/number.hpp"
#include "cli/commands.hpp"
#include "cli/command_line.hpp"
#include "cli/help.hpp"
#include "fit/command.hpp"
#include "fit/coverage.hpp"
#include "model/options.hpp"

namespace po = boost::program_options;

namespace tra::cli {
namespace {

using namespace tra::fit;

const char* kUsage =
    "usage: tra fit [STUDY.ini] --fit.data=FILE --fit.params=OPTION,... [--fit.lower.OPTION=X --fit.upper.OPTION=X ...]\n"
    "               [--fit.sigma.COLUMN=X ...] [--section.key=value ...] --out DIR\n"
    "       tra fit [STUDY.ini] --fit.cases=A.ini,B.ini --fit.target.CASE.CONTROLLER.METRIC=X ... --fit.params=... --out DIR\n"
    "       tra fit --coverage N [--coverage-t-end T] [--fit.threads=K] [--out DIR]\n"
    "\n"
    "Fits numeric model options (fit.params, each with fit.lower.* and fit.upper.*; the start is the\n"
    "study's value) by weighted least squares: the cost is the sum over every residual of\n"
    "((simulated - observed) / sigma)^2, minimised by a derivative-free NLopt algorithm (LN_BOBYQA)\n"
    "from the study's values and from fit.starts - 1 Sobol points of the box.\n"
    "\n"
    "Data (fit.data): a CSV with t and any of trajectory.csv's columns (SI units); the simulation is\n"
    "compared at the data's times: linear between the two grid rows that bracket a time, the row\n"
    "itself at a sample instant, and for the held quantities of a sampled controller (phi_meas, u_cmd,\n"
    "u, s, f_hat) the row at or before the time. sigma defaults to 1 in the column's unit: give\n"
    "fit.sigma.COLUMN (the noise level) for a real fit.\n"
    "Targets (fit.target.CASE.CONTROLLER.METRIC): metric values of the cases of fit.cases (named by\n"
    "their files' stems; the study itself, named 'study', without fit.cases) run with that\n"
    "controller; METRIC is one of docs/model.md section 6's or peak_error_pct. The command line's model\n"
    "options apply to every case.\n"
    "Noise: a run that names sensor.noise_file replays it (the data's own run, when its noise is\n"
    "known); otherwise it uses its sensor.seed, the same for every candidate, and the difference\n"
    "between that noise and the data's is treated as measurement error.\n"
    "Discrete choices (fit.enumerate=OPTION:v1|v2;...) are fitted one combination at a time and\n"
    "compared by their cost; the best is reported.\n"
    "\n"
    "At the optimum: the Jacobian of the weighted residuals by central differences, the Gauss-Newton\n"
    "covariance s^2 (J^T W J)^-1 (s^2 = 1 when every column and target has a sigma given, else\n"
    "chi2 / dof), 95 % intervals (normal, or Student t with the estimated variance), singular values\n"
    "and condition number of the range-scaled Jacobian, the correlation matrix. A parameter along a\n"
    "singular value below fit.svd_tol times the largest, or whose interval is wider than its bounds,\n"
    "is reported as not identifiable, without an interval.\n"
    "\n"
    "Writes into DIR: fit.json (settings, start, every combination and start, the statistics, stop\n"
    "reason), fitted.ini (`tra simulate DIR/fitted.ini` reproduces the fitted run; with several runs\n"
    "also fitted_CASE_CONTROLLER.ini), residuals.csv, overlay.png/.svg and residuals.png/.svg.\n"
    "--coverage N fits N synthetic data sets with known parameters (src/fit/coverage.hpp) and counts\n"
    "how often the 95 % intervals hold the true values; with --out it writes coverage.json.\n";

po::options_description Flags() {
  po::options_description flags("fit options");
  flags.add_options()("help,h", "print this help")(
      "out,o", po::value<std::string>()->value_name("DIR"), "output folder (created if needed)")(
      "no-figures", po::bool_switch(), "skip the figures (gnuplot is then not needed)")(
      "gnuplot", po::value<std::string>()->default_value("gnuplot")->value_name("PROGRAM"),
      "the gnuplot program, looked up on PATH")(
      "coverage", po::value<long>()->value_name("N"),
      "check the intervals on N synthetic data sets instead of fitting (see above)")(
      "coverage-t-end", po::value<double>()->default_value(1.0)->value_name("T"),
      "length of the synthetic runs of --coverage [s]");
  return flags;
}

int CoverageMode(const Invocation& inv, const FitOptions& options, std::ostream& out) {
  CoverageSettings settings;
  settings.repetitions = inv.flags["coverage"].as<long>();
  settings.t_end = inv.flags["coverage-t-end"].as<double>();
  settings.threads = static_cast<int>(options.threads);
  if (settings.repetitions < 1) throw UsageError("--coverage must be >= 1, is " + std::to_string(settings.repetitions));
  if (!(settings.t_end >= 0.5 && settings.t_end <= 60))
    throw UsageError("--coverage-t-end must be in [0.5, 60] s, is " + FormatDouble(settings.t_end));
  if (inv.Has("out")) EnsureWritableDir(inv.Flag("out"));
  const CoverageResult r = RunCoverage(settings);
  PrintCoverage(r, out);
  if (inv.Has("out")) {
    WriteFileAtomically(inv.Flag("out") + "/coverage.json", CoverageJson(r).dump(2) + "\n");
    out << "wrote " << inv.Flag("out") << "/coverage.json\n";
  }
  return kExitOk;
}

}  // namespace

int Fit(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  const po::options_description flags = Flags();
  FitInputs inputs;
  Invocation inv = ParseArgs(args, flags, inputs.Groups());
  if (inv.Has("help")) {
    out << kUsage << "\n" << flags << "\n" << DescribeFitOptions() << "\n"
        << Describe("Model options (also INI keys: [section] key = value)", ModelOptions()) << "\n"
        << "Exit codes: 0 ok, 1 gnuplot missing or failed, or I/O error, 2 bad input (options, study, data),\n"
        << "3 no start could be simulated.\n";
    return kExitOk;
  }
  inv.Load(inputs.Groups());
  if (inv.Has("coverage")) return CoverageMode(inv, inputs.options, out);
  if (!inv.Has("out")) throw UsageError("--out DIR is required");
  FitCommandOptions options;
  options.out_dir = inv.Flag("out");
  options.figures = !inv.Switch("no-figures");
  options.gnuplot = inv.Flag("gnuplot");
  options.progress = &err;
  options.on_start = [&out](const FitStudy& study) { out << FitHeader(study); };
  PrintFitRun(RunFitCommand(inv, inputs, options), options.out_dir, out);
  return kExitOk;
}

}  // namespace tra::cli
