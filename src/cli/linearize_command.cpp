// `tra linearize`: the linear analysis of the loop about an operating point
// (docs/model.md 8): linear.json, bode.png/svg, nyquist.png/svg and a table.
#include <ostream>

#include "base/files.hpp"
#include "cli/commands.hpp"
#include "cli/command_line.hpp"
#include "cli/help.hpp"
#include "io/study_requirements.hpp"
#include "linear/analysis.hpp"
#include "linear/options.hpp"
#include "linear/output.hpp"
#include "linear/report.hpp"
#include "model/options.hpp"
#include "plot/gnuplot.hpp"
#include "model/params_of.hpp"

namespace po = boost::program_options;

namespace tra::cli {
namespace {

const char* kUsage =
    "usage: tra linearize [STUDY.ini] [--section.key=value ...] [--linearize.key=value ...] --out DIR\n\n"
    "Linearises the closed loop of the study about an operating point: the state of its\n"
    "simulation at linearize.t_op (default: the end), with the mass held where it is.\n"
    "The plant's input is delayed (controller.delay_samples), lagged (actuator.tau) and\n"
    "scaled (actuator.effectiveness) as in the simulator and sampled under the exact\n"
    "zero-order hold; the loop is broken at the plant input. Writes DIR/linear.json\n"
    "(matrices, closed-loop poles in z and s, gain, phase and delay margins, peak\n"
    "sensitivity, noise-to-input gain), DIR/bode.png/.svg and DIR/nyquist.png/.svg, and\n"
    "prints the poles and margins. Refused (exit 2) where no linearisation exists:\n"
    "controller.switching=sign, an operating point outside the boundary layer or with the\n"
    "input limited, a delay with the continuous controller.\n\n";

po::options_description Flags() {
  po::options_description flags("linearize options");
  flags.add_options()("help,h", "print this help")(
      "out,o", po::value<std::string>()->value_name("DIR"), "output folder (created if needed)")(
      "no-figures", po::bool_switch(), "skip the figures (gnuplot is then not needed)")(
      "report", po::value<std::string>()->value_name("DIR"),
      "instead: write the analysis report (reports/analysis) of the study's PID and AISMC at its end and at t = 0, "
      "with sweeps of mass.J_m, actuator.tau and controller.delay_samples")(
      "gnuplot", po::value<std::string>()->default_value("gnuplot")->value_name("PROGRAM"),
      "the gnuplot program, looked up on PATH");
  return flags;
}

}  // namespace

int Linearize(const std::vector<std::string>& args, std::ostream& out, std::ostream& /*err*/) {
  const po::options_description flags = Flags();
  Params params;
  linear::LinearizeOptions options;
  config::TableGroup<Params> model(ModelOptions(), params);
  config::TableGroup<linear::LinearizeOptions> linearize(linear::LinearizeTable(), options);
  // A study's [requirements] are read and their formulas checked; the linear analysis does not use them.
  requirements::RequirementsGroup requirements_section;
  Invocation inv = ParseArgs(args, flags, {&model, &linearize, &requirements_section});
  if (inv.Has("help")) {
    out << kUsage << Visible("linearize options", flags) << "\n"
        << Describe("Linearize options ([linearize] in a study file)", linear::LinearizeTable()) << "\n"
        << Describe("Model options (also INI keys: [section] key = value)", ModelOptions()) << "\n"
        << "Exit codes: 0 ok, 1 gnuplot or I/O failure, 2 bad input or no linearisation, 3 simulation failure.\n";
    return kExitOk;
  }
  inv.Load({&model, &linearize, &requirements_section});
  inv.Check([&] { RefuseSensitivity(params, "tra linearize"); });
  if (inv.Has("report")) {
    inv.Check([&] { params.Validate(); });
    if (!inv.Switch("no-figures")) plot::CheckGnuplot(inv.Flag("gnuplot"));
    linear::WriteAnalysisReport(params, inv.Flag("report"), !inv.Switch("no-figures"), inv.Flag("gnuplot"), out);
    return kExitOk;
  }
  if (!inv.Has("out")) throw UsageError("--out DIR is required");
  const std::string dir = inv.Flag("out");
  inv.Check([&] {
    params.Validate();
    options.Validate();
  });
  const bool figures = !inv.Switch("no-figures");
  if (figures) plot::CheckGnuplot(inv.Flag("gnuplot"));
  const linear::LinearResult result =
      AsUsage("", [&] { return linear::Analyse(params, options.t_op, options.Range()); });
  EnsureWritableDir(dir);
  WriteFileAtomically(dir + "/linear.json", linear::LinearJson(params, options, result).dump(2) + "\n");
  if (figures) linear::DrawLinearFigures(result, options.Range(), linear::Caption(params, result), dir, inv.Flag("gnuplot"));
  out << linear::LinearTable(params, result) << "wrote " << dir << "/linear.json"
      << (figures ? ", bode.png/.svg and nyquist.png/.svg" : "") << "\n";
  return kExitOk;
}

}  // namespace tra::cli
