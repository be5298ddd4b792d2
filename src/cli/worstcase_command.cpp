// `tra worstcase`: the worst case of a Monte Carlo study's uncertainty set,
// searched by NLopt, compared with the worst Monte Carlo sample.
#include <chrono>
#include <iostream>

#include "base/errors.hpp"
#include "base/files.hpp"
#include "base/format.hpp"
#include "base/number.hpp"
#include "base/parallel.hpp"
#include "cli/commands.hpp"
#include "cli/command_line.hpp"
#include "cli/help.hpp"
#include "model/options.hpp"
#include "montecarlo/study.hpp"
#include "worstcase/output.hpp"
#include "worstcase/worstcase.hpp"

namespace po = boost::program_options;
namespace mc = tra::montecarlo;
namespace wc = tra::worstcase;

namespace tra::cli {
namespace {

const char* kWorstcaseUsage =
    "usage: tra worstcase STUDY.ini [--worstcase.key=value ...] [--section.key=value ...]\n"
    "                     [--uncertain.OPTION=DIST ...] [--compare DIR|runs.csv] --out DIR\n"
    "\n"
    "Searches the box of a Monte Carlo study's [uncertain] inputs for the values that maximise\n"
    "worstcase.metric, for every controller of mc.controllers: uniform and truncnormal inputs\n"
    "over their support, normal and lognormal ones within worstcase.sigma_bound sigma (choice\n"
    "inputs are refused). NLopt's GN_DIRECT_L (worstcase.global_evals evaluations) then\n"
    "LN_BOBYQA from the global best (worstcase.local_evals). Every evaluation uses the study's\n"
    "sensor.seed (common random numbers), so the metric is a deterministic function of the inputs.\n"
    "The worst case is compared with the worst sample of --compare (a study folder of the same\n"
    "study, or its runs.csv) or, without it, of worstcase.samples samples run here.\n"
    "\n"
    "Writes into DIR: worst_<controller>.ini (the study at the worst inputs: `tra simulate\n"
    "DIR/worst_pid.ini --out X` replays it), history.csv (every evaluation), summary.json and\n"
    "report.md.\n";

po::options_description Flags() {
  po::options_description flags("worstcase options");
  flags.add_options()("help,h", "print this help")(
      "out,o", po::value<std::string>()->value_name("DIR"), "output folder (created if needed)")(
      "compare", po::value<std::string>()->value_name("DIR"),
      "a study folder (or runs.csv) of the same study whose worst sample is compared");
  return flags;
}

int Body(const std::vector<std::string>& args, std::ostream& out) {
  const po::options_description flags = Flags();
  mc::StudyInput input;
  wc::WorstcaseOptions options;
  config::TableGroup<wc::WorstcaseOptions> group(wc::WorstcaseTable(), options);
  std::vector<config::Group*> groups = input.groups();
  groups.push_back(&group);
  Invocation inv = ParseArgs(args, flags, groups);
  if (inv.Has("help")) {
    out << kWorstcaseUsage << "\n" << flags << "\n"
        << Describe("Search settings (also INI keys of [worstcase])", wc::WorstcaseTable()) << "\n"
        << "The study's [mc] and [uncertain] sections and model options are those of tra montecarlo --help.\n";
    return kExitOk;
  }
  if (!inv.Has("out")) throw UsageError("--out DIR is required");
  inv.Load(groups);
  const mc::Study study = mc::MakeStudy(inv, input);
  inv.Check([&] { options.Validate(); });
  if (study.inputs.empty()) throw UsageError("tra worstcase: the study has no [uncertain] input");
  const wc::Box box = wc::MakeBox(study, options.sigma_bound);
  const int threads = ResolveThreads(options.threads);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<wc::Search> searches(study.mc.controllers.size());
  ParallelFor(static_cast<long>(searches.size()), threads, [&](long c, int) {
    searches[static_cast<size_t>(c)] = wc::FindWorstCase(study, options, box, study.mc.controllers[static_cast<size_t>(c)]);
  });
  std::vector<wc::SampleWorst> samples;
  std::string source;
  if (inv.Has("compare")) {
    samples = wc::WorstOfRunsCsv(study, options, inv.Flag("compare"));
    source = "`" + inv.Flag("compare") + "`";
  } else if (options.samples > 0) {
    samples = wc::WorstOfSamples(study, options, options.samples, threads);
    source = std::to_string(options.samples) + " samples of the study (mc.sampling, mc.seed) run here";
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  wc::WriteWorstcase(study, options, box, searches, samples, source, wall, inv.Flag("out"));
  for (size_t c = 0; c < searches.size(); ++c) {
    const wc::Search& s = searches[c];
    out << ControllerName(s.controller) << ": worst " << options.metric << " " << Significant(s.worst_value, 6)
        << " (nominal " << Significant(s.nominal_value, 6) << ", " << s.history.size() << " evaluations)";
    if (c < samples.size() && samples[c].present)
      out << ", worst sample " << Significant(samples[c].value, 6) << " (run " << samples[c].run << ")";
    out << "\n";
  }
  out << "wrote " << inv.Flag("out") << "/history.csv, summary.json, report.md and worst_<controller>.ini\n";
  return kExitOk;
}

}  // namespace

int Worstcase(const std::vector<std::string>& args, std::ostream& out, std::ostream& /*err*/) {
  return Body(args, out);
}

}  // namespace tra::cli
