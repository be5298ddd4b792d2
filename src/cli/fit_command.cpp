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
#include "io/study_requirements.hpp"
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
    "Data (fit.data): a CSV with t and any of trajectory.csv's columns (SI units), compared at its times (linear\n"
    "between the grid rows around a time; the held quantities of a sampled controller, phi_meas, u_cmd, u, s,\n"
    "f_hat, from the row at or before it); sigma defaults to 1 in the column's unit: give fit.sigma.COLUMN.\n"
    "Targets (fit.target.CASE.CONTROLLER.METRIC): metrics (docs/model.md section 6, peak_error_pct) of the cases\n"
    "of fit.cases (named by their files' stems; without it the study, 'study'); model options apply to each.\n"
    "Noise: a run replays sensor.noise_file if it names one, else uses its sensor.seed for every candidate.\n"
    "Discrete choices (fit.enumerate=OPTION:v1|v2;...) are fitted one combination at a time and compared.\n"
    "\n"
    "At each distinct minimum (end points outside each other's 95 % intervals): the Jacobian by central\n"
    "differences, the misfit test (sigmas given: chi2/dof above the 99.9 % point of chi2_dof/dof is a MISFIT,\n"
    "stated first; the intervals are then scaled by s^2 = chi2/dof, or refused at 0 degrees of freedom), the\n"
    "Gauss-Newton 95 % intervals checked against the chi2 along them and replaced by the profile-likelihood\n"
    "interval (the others re-minimised; chi2 rising by s^2 q^2) for a parameter on or across a bound or far\n"
    "from quadratic, singular values, correlations, and per data column the lag-1 autocorrelation and runs\n"
    "test of the residuals. Identifiable: an interval inside the bounds, its profile closed on both sides.\n"
    "NOT UNIQUE: another minimum within chi2_1(0.95) = 3.84 s^2 of the best (src/fit/run.hpp).\n"
    "\n"
    "Writes into DIR: fit.json (settings, start, every combination and start, the statistics, stop\n"
    "reason), fitted.ini (`tra simulate DIR/fitted.ini` reproduces the fitted run; with several runs\n"
    "also fitted_CASE_CONTROLLER.ini), residuals.csv, overlay.png/.svg and residuals.png/.svg.\n"
    "--coverage N fits N synthetic data sets of truths drawn in a box from starts 30 % off, at the fit options\n"
    "given (src/fit/coverage.hpp), and passes when every 95 % interval holds its truth in at least 90 % of\n"
    "them; with --out it writes coverage.json.\n";

po::options_description Flags() {
  po::options_description flags("fit options");
  flags.add_options()("help,h", "print this help")(
      "out,o", po::value<std::string>()->value_name("DIR"), "output folder (created if needed)")(
      "no-figures", po::bool_switch(), "skip the figures (gnuplot is then not needed)")(
      "gnuplot", po::value<std::string>()->default_value("gnuplot")->value_name("PROGRAM"),
      "the gnuplot program, looked up on PATH")(
      "coverage", po::value<long>()->value_name("N"),
      "check the intervals on N (at least 20) synthetic data sets instead of fitting (see above)")(
      "coverage-t-end", po::value<double>()->default_value(1.0)->value_name("T"),
      "length of the synthetic runs of --coverage [s]");
  return flags;
}

int CoverageMode(const Invocation& inv, const FitOptions& options, std::ostream& out) {
  CoverageSettings settings;
  settings.repetitions = inv.flags["coverage"].as<long>();
  settings.t_end = inv.flags["coverage-t-end"].as<double>();
  settings.threads = static_cast<int>(options.threads);
  settings.fit = options;
  if (settings.repetitions < 20)
    throw UsageError("--coverage must be >= 20 (a share of 90 % needs that many), is " +
                     std::to_string(settings.repetitions));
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
  // A study's [requirements] are read and their formulas checked; the fit does not use them.
  requirements::RequirementsGroup requirements_section;
  std::vector<config::Group*> groups = inputs.Groups();
  groups.push_back(&requirements_section);
  Invocation inv = ParseArgs(args, flags, groups);
  if (inv.Has("help")) {
    out << kUsage << "\n" << Visible("fit options", flags) << "\n" << DescribeFitOptions() << "\n"
        << Describe("Model options (also INI keys: [section] key = value)", ModelOptions()) << "\n"
        << "Exit codes: 0 ok, 1 gnuplot missing or failed, or I/O error, 2 bad input (options, study, data),\n"
        << "3 no start could be simulated, 130 (143) interrupted by Ctrl-C (SIGTERM): nothing written.\n";
    return kExitOk;
  }
  inv.Load(groups);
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
