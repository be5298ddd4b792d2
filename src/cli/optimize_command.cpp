// `tra optimize` and `tra pareto`: gain optimisation with NLopt over a
// scenario set with common random numbers, and the RMSE-effort front.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli/commands.hpp"
#include "io/options.hpp"
#include "io/output.hpp"
#include "io/study.hpp"
#include "io/text.hpp"
#include "optimize/driver.hpp"
#include "optimize/figures.hpp"
#include "optimize/output.hpp"
#include "optimize/pareto.hpp"
#include "optimize/readme.hpp"
#include "optimize/run.hpp"
#include "optimize/setup.hpp"
#include "report/gnuplot.hpp"
#include "sim/parallel.hpp"

#ifndef TRA_SOURCE_DIR
#define TRA_SOURCE_DIR "."
#endif

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace tra::cli {
namespace {

using namespace tra::optimize;

std::vector<std::string> DefaultScenarios() {
  return {TRA_SOURCE_DIR "/studies/case1.ini", TRA_SOURCE_DIR "/studies/case2.ini"};
}

// A bound of an unknown gain on the command line gets the list of gains
// (Boost would only say "unrecognised option").
void CheckBoundNames(const std::vector<std::string>& args) {
  for (const auto& a : args) {
    for (const char* prefix : {"--optimize.lower.", "--optimize.upper."}) {
      const std::string p = prefix;
      if (a.rfind(p, 0) != 0) continue;
      const std::string gain = a.substr(p.size(), a.find('=') == std::string::npos ? std::string::npos
                                                                                     : a.find('=') - p.size());
      if (!FindGain(gain))
        throw UsageError(p.substr(2) + gain + ": unknown gain '" + gain + "' (gains: " +
                         GainNames(ControllerType::kPid) + ", " + GainNames(ControllerType::kAismc) + ")");
    }
  }
}

// The progress line: only when stderr is a terminal, at most 5 times a second.
class Progress {
 public:
  Progress(std::ostream& err, bool enabled, std::string label)
      : err_(err), enabled_(enabled && &err == &std::cerr && ::isatty(STDERR_FILENO)), label_(std::move(label)),
        t0_(std::chrono::steady_clock::now()) {}
  ~Progress() { Finish(); }

  void Update(long evaluations, double best_j, const std::string& phase) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (shown_ && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    shown_ = true;
    const double elapsed = std::chrono::duration<double>(now - t0_).count();
    err_ << "\r" << label_ << ": " << evaluations << " evaluations (" << phase << "), best J " << Significant(best_j, 7)
         << ", " << std::fixed << std::setprecision(1) << elapsed << " s   " << std::defaultfloat << std::flush;
  }
  void Finish() {
    if (enabled_ && shown_) err_ << "\n" << std::flush;
    shown_ = false;
  }
  bool enabled() const { return enabled_; }

 private:
  std::ostream& err_;
  bool enabled_;
  std::string label_;
  std::chrono::steady_clock::time_point t0_, last_;
  bool shown_ = false;
};

po::options_description OptimizeCommandOptions() {
  po::options_description command("optimize options");
  command.add_options()("help,h", "print this help")(
      "out,o", po::value<std::string>()->value_name("DIR"), "output folder (created if needed)")(
      "evaluate", po::value<std::string>()->value_name("STUDY.ini"),
      "do not optimise: evaluate J at the gains of STUDY.ini's [controller] (e.g. DIR/best.ini, with "
      "DIR/optimize.ini as the study) and print it; with --out also write evaluation.json")(
      "no-figures", po::bool_switch(), "skip the figures (gnuplot is then not needed)")(
      "gnuplot", po::value<std::string>()->default_value("gnuplot")->value_name("PROGRAM"),
      "the gnuplot program, looked up on PATH");
  return command;
}

const char* kOptimizeUsage =
    "usage: tra optimize [STUDY.ini] [--optimize.key=value ...] [--section.key=value ...] --out DIR\n"
    "       tra optimize [STUDY.ini] [--optimize.key=value ...] --evaluate GAINS.ini [--out DIR]\n"
    "\n"
    "Tunes the gains of one controller with NLopt. Every candidate is simulated on the same\n"
    "scenarios x seeds (common random numbers), so J is a deterministic function of the gains:\n"
    "\n"
    "  J = statistic over the samples of  w_rmse RMSE/RMSE0 + w_effort E/E0 + w_tv TV/TV0\n"
    "\n"
    "each term divided by the start gains' mean value (optimize.normalize), so the weights are\n"
    "dimensionless and J(start) = w_rmse + w_effort + w_tv with statistic = mean. A sample whose\n"
    "simulation fails costs optimize.penalty and is recorded with its status.\n"
    "\n"
    "The start is the study's [controller] (default: the paper's gains); the study's other sections\n"
    "are not used: each scenario file (optimize.scenarios, default studies/case1.ini and case2.ini)\n"
    "gives its plant, reference, sensor and integrator, then the command-line model options\n"
    "(--sim.t_end=2, ...) apply to every scenario, and the tuned controller replaces its [controller].\n"
    "Constraints (max overshoot, saturated fraction, |u|, mean effort) go to NLopt as inequality\n"
    "constraints; algorithms that cannot take them are refused. A global algorithm (GN_*, G_MLSL*)\n"
    "is followed by a local polish (optimize.polish).\n"
    "\n"
    "Writes into DIR: result.json (best gains, J, every metric per scenario and seed, the start for\n"
    "comparison, NLopt's stop reason, wall time, evaluations per second), history.csv (every\n"
    "evaluation), best.ini (scenario 1 with the best gains: `tra simulate best.ini` reproduces its\n"
    "first-seed run), best_<name>.ini for every scenario, optimize.ini and scenarios/ (the\n"
    "resolved set-up: `tra optimize DIR/optimize.ini --evaluate DIR/best.ini` prints J bit for bit),\n"
    "convergence.png/.svg and trajectories_<name>.png/.svg (start against optimised).\n"
    "A progress line goes to stderr when it is a terminal.\n";

struct OptimizeContext {
  StudyArgs study;
  Setup setup;
  Problem problem;
  ObjectiveSpec spec;
  DriverPlan plan;
};

OptimizeContext PrepareOptimize(const std::vector<std::string>& args, const po::options_description& command) {
  CheckBoundNames(args);
  OptimizeContext c;
  c.study = ParseStudyArgs(args, command);
  return c;
}

void Resolve(OptimizeContext& c, const std::vector<std::string>& args, std::ostream& err) {
  c.setup = MakeSetup(c.study, args, DefaultScenarios());
  std::vector<std::string> notes;
  c.problem = LoadProblem(c.setup, std::nullopt, std::nullopt, &notes);
  if (c.setup.options.max_abs_u) {
    bool binds = false;
    for (const auto& sc : c.problem.scenarios) binds = binds || *c.setup.options.max_abs_u < sc.params.actuator.u_max;
    if (!binds)
      notes.push_back("optimize.max_abs_u = " + FormatDouble(*c.setup.options.max_abs_u) +
                      " is not below actuator.u_max in any scenario: the applied u never exceeds u_max, so this "
                      "constraint cannot bind (optimize.max_saturated_fraction limits saturation)");
  }
  for (const auto& n : notes) err << "tra optimize: note: " << n << "\n";
  c.spec = MakeObjectiveSpec(c.setup.options, c.problem);
  c.plan = PlanStages(c.setup.options, !c.spec.constraints.empty());
}

void PrintGainTable(std::ostream& out, const Problem& problem, const std::vector<double>& start,
                    const std::vector<double>& best) {
  out << "  " << std::left << std::setw(8) << "gain" << std::setw(14) << "start" << std::setw(22) << "optimised"
      << "bounds\n";
  for (size_t i = 0; i < problem.gains.size(); ++i)
    out << "  " << std::setw(8) << problem.gains[i]->name << std::setw(14) << Significant(start[i], 8) << std::setw(22)
        << Significant(best[i], 10) << "[" << Significant(problem.lower[i], 6) << ", " << Significant(problem.upper[i], 6) << "] "
        << problem.gains[i]->unit << "\n";
  out << std::right;
}

void PrintScenarioTable(std::ostream& out, const Problem& problem, const Evaluation& start, const Evaluation& best) {
  const auto s0 = Summarize(problem, start), s1 = Summarize(problem, best);
  out << "  scenario (mean over " << problem.seeds << " seed" << (problem.seeds > 1 ? "s" : "")
      << ")   rmse_deg start -> optimised   effort start -> optimised   tv_u start -> optimised\n";
  for (size_t s = 0; s < s0.size(); ++s)
    out << "  " << std::left << std::setw(10) << problem.scenarios[s].name << std::right << "   "
        << Significant(RadToDeg(s0[s].rmse_rad), 5) << " -> " << Significant(RadToDeg(s1[s].rmse_rad), 5) << "   "
        << Significant(s0[s].effort, 6) << " -> " << Significant(s1[s].effort, 6) << "   " << Significant(s0[s].tv_u, 6) << " -> "
        << Significant(s1[s].tv_u, 6) << "\n";
}

int EvaluateMode(const OptimizeContext& c, const std::string& file, std::ostream& out) {
  Params candidate;
  try {
    candidate = LoadStudyFile(file);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--evaluate: ") + e.what());
  }
  std::vector<double> x;
  for (const auto* g : c.problem.gains) x.push_back(GetGain(*g, candidate.controller));
  const int threads = ResolveThreads(static_cast<int>(c.setup.options.threads));
  Objective objective(c.problem, c.spec, SimulationSamples(c.problem, threads), threads);
  const Evaluation start = objective.EvaluateStart();
  Evaluation e = objective.Evaluate(x, /*check_bounds=*/false);
  e.index = 1;
  e.phase = "evaluate";
  out << "tra optimize --evaluate " << file << ": " << ControllerName(c.problem.controller) << ", "
      << c.problem.scenarios.size() << " scenario(s) x " << c.problem.seeds << " seed(s)\n";
  PrintGainTable(out, c.problem, c.problem.start, x);
  PrintScenarioTable(out, c.problem, start, e);
  out << "J = " << FormatDouble(e.J) << (e.feasible ? "" : "  (infeasible)") << "  (start: " << FormatDouble(start.J)
      << ")\n";
  if (c.study.command.count("out")) {
    const std::string dir = c.study.command["out"].as<std::string>();
    EnsureWritableDir(dir);
    nlohmann::json j = EvaluationJson(c.problem, c.spec, e);
    j["file"] = file;
    j["start"] = EvaluationJson(c.problem, c.spec, start);
    WriteFileAtomically(dir + "/evaluation.json", j.dump(2) + "\n");
    out << "wrote " << dir << "/evaluation.json\n";
  }
  return kExitOk;
}

void WriteOptimizeOutputs(const OptimizeContext& c, const OptimizationOutcome& outcome, const std::string& dir,
                          bool figures, const std::string& gnuplot, std::vector<std::string>& written) {
  const Problem& problem = c.problem;
  const Evaluation& best = outcome.best_evaluation();
  WriteFileAtomically(dir + "/result.json", ResultJson(c.setup, problem, c.spec, c.plan, outcome).dump(2) + "\n");
  WriteFileAtomically(dir + "/history.csv", HistoryCsv(problem, c.spec, outcome.history));
  written.insert(written.end(), {"result.json", "history.csv"});
  std::ostringstream gains;
  for (size_t i = 0; i < problem.gains.size(); ++i)
    gains << (i ? ", " : "") << problem.gains[i]->name << " = " << FormatDouble(best.x[i]);
  fs::create_directories(dir + "/scenarios");
  for (size_t s = 0; s < problem.scenarios.size(); ++s) {
    const Scenario& sc = problem.scenarios[s];
    const std::string header =
        "Written by tra optimize: scenario " + sc.name + " (" + sc.file + ") with the optimised " +
        ControllerName(problem.controller) + " gains\n" + gains.str() + "\n" +
        "J = " + FormatDouble(best.J) + " over " + std::to_string(problem.scenarios.size()) + " scenario(s) x " +
        std::to_string(problem.seeds) + " seed(s); this file is one of them (seed " +
        std::to_string(problem.SeedOf(static_cast<long>(s) * problem.seeds)) + ").\n" +
        "tra simulate THIS.ini --out OUT reproduces result.json's best.samples entry of this scenario and seed\n"
        "bit for bit; --sensor.seed=S gives the other seeds. J itself:\n"
        "tra optimize optimize.ini --evaluate THIS.ini (in this folder).";
    const std::string text = StudyIni(problem, s, best.x, header);
    WriteFileAtomically(dir + "/" + BestFileName(problem, s), text);
    if (s == 0) WriteFileAtomically(dir + "/best.ini", text);
    const std::string scenario_header = "Written by tra optimize: scenario " + sc.name + " as resolved from " + sc.file +
                                        " and the command-line model options, with the start gains.";
    WriteFileAtomically(dir + "/" + ScenarioFileName(problem, s), StudyIni(problem, s, problem.start, scenario_header));
    written.push_back(BestFileName(problem, s));
  }
  written.insert(written.begin() + 2, "best.ini");
  WriteFileAtomically(dir + "/optimize.ini",
                      SetupIni(c.setup, problem,
                               "Written by tra optimize: the resolved set-up of this optimisation.\n"
                               "tra optimize optimize.ini --out OTHER repeats it; "
                               "tra optimize optimize.ini --evaluate best.ini prints its J."));
  written.insert(written.end(), {"optimize.ini", "scenarios/"});
  if (!figures) return;
  DrawFigure(ConvergenceFigure(problem, outcome.history,
                               "Convergence: " + ControllerName(problem.controller) + ", " + c.plan.main.algorithm +
                                   (c.plan.polish ? " then " + c.plan.polish_stage.algorithm : std::string()) +
                                   ", J " + Significant(outcome.start().J, 4) + " → " + Significant(best.J, 4)),
             dir, gnuplot);
  written.push_back("convergence.png/.svg");
  for (size_t s = 0; s < problem.scenarios.size(); ++s) {
    const long sample = static_cast<long>(s) * problem.seeds;
    const auto* noise = problem.scenarios[s].noise.get();
    const auto start_rows = TrajectoryPlotRows(problem.SampleParams(sample, problem.start), noise);
    const auto best_rows = TrajectoryPlotRows(problem.SampleParams(sample, best.x), noise);
    const std::string stem = "trajectories_" + problem.scenarios[s].name;
    DrawFigure(TrajectoryFigure(stem,
                                problem.scenarios[s].name + " (seed " + std::to_string(problem.SeedOf(sample)) +
                                    "), " + ControllerName(problem.controller) + ": start against optimised gains",
                                start_rows, best_rows),
               dir, gnuplot);
    written.push_back(stem + ".png/.svg");
  }
}

const char* kParetoUsage =
    "usage: tra pareto [STUDY.ini] [--optimize.key=value ...] [--pareto.key=value ...] --out DIR\n"
    "\n"
    "Traces the RMSE-effort trade-off of the PID and the AISMC by an epsilon-constraint sweep: for\n"
    "each controller the gains of least mean RMSE over the scenario set, the gains of least mean\n"
    "effort, and between them pareto.points - 2 points minimising the mean RMSE subject to mean\n"
    "effort <= epsilon, epsilon stepping down evenly, each point warm-started from its neighbour.\n"
    "The scenario set, seeds, bounds, threads and any constraints (optimize.max_*) are those of\n"
    "[optimize] (see tra optimize --help); optimize.params lists the gains to vary (each gain\n"
    "goes to its own controller; a controller with none listed varies all its active gains).\n"
    "\n"
    "Writes into DIR: front.csv (every point), pareto.json (the points, the study's gains, the\n"
    "comparison at equal effort), pareto.png/.svg (both fronts, the study's gains marked) and\n"
    "README.md (the report: with --optimized, also the results of earlier tra optimize runs).\n"
    "A progress line goes to stderr when it is a terminal.\n";

}  // namespace

int Pareto(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  po::options_description command("pareto options");
  command.add_options()("help,h", "print this help")(
      "out,o", po::value<std::string>()->value_name("DIR"), "output folder (created if needed)")(
      "optimized", po::value<std::string>()->value_name("DIR,..."),
      "result folders of tra optimize runs (comma-separated) whose results README.md includes")(
      "regenerate", po::value<std::string>()->value_name("COMMAND"),
      "the command README.md names as the one that regenerates it")(
      "no-figures", po::bool_switch(), "skip the figure (gnuplot is then not needed)")(
      "gnuplot", po::value<std::string>()->default_value("gnuplot")->value_name("PROGRAM"),
      "the gnuplot program, looked up on PATH");
  command.add(OptimizeOptionsDescription());
  command.add(ParetoOptionsDescription());
  try {
    CheckBoundNames(args);
    StudyArgs study = ParseStudyArgs(args, command);
    if (study.command.count("help")) {
      out << kParetoUsage << "\n" << command << "\n" << ModelOptionsDescription() << "\n"
          << "Exit codes: 0 ok, 1 gnuplot missing or failed, or I/O error, 2 bad input, 3 the start gains fail.\n";
      return kExitOk;
    }
    Setup setup = MakeSetup(study, args, DefaultScenarios());
    const ParetoOptions pareto = ReadParetoOptions(study.command);
    CheckAlgorithm("pareto.algorithm", pareto.algorithm, true);
    std::vector<Problem> problems;
    for (const auto& name : pareto.controllers) {
      const ControllerType type = name == "pid" ? ControllerType::kPid : ControllerType::kAismc;
      std::vector<std::string> params;
      for (const auto& g : setup.options.params)
        if (FindGain(g)->controller == type) params.push_back(g);
      problems.push_back(LoadProblem(setup, type, params));
      MakeObjectiveSpec(setup.options, problems.back());  // refuses a bad objective before any work
    }
    if (!study.command.count("out")) throw UsageError("--out DIR is required");
    const std::string dir = study.command["out"].as<std::string>();
    ReadmeInputs readme;
    if (study.command.count("optimized")) {
      for (const auto& d : SplitList(study.command["optimized"].as<std::string>())) {
        std::ifstream in(d + "/result.json");
        if (!in) throw UsageError("--optimized: cannot read " + d + "/result.json");
        nlohmann::json j;
        try {
          j = nlohmann::json::parse(in);
        } catch (const nlohmann::json::exception& e) {
          throw UsageError("--optimized: " + d + "/result.json: " + e.what());
        }
        const std::string rel = fs::path(d).lexically_relative(fs::path(dir)).string();
        readme.optimized.emplace_back(rel.empty() ? d : rel, j);
      }
    }
    EnsureWritableDir(dir);
    const bool figures = !study.command["no-figures"].as<bool>();
    const std::string gnuplot = study.command["gnuplot"].as<std::string>();
    if (figures) report::CheckGnuplot(gnuplot);

    const int threads = ResolveThreads(static_cast<int>(setup.options.threads));
    std::vector<ParetoFront> fronts;
    for (auto& problem : problems) {
      const std::string label = "tra pareto " + ControllerName(problem.controller);
      Progress progress(err, true, label);
      ProgressFn on_eval;
      if (progress.enabled())
        on_eval = [&progress](const std::vector<Evaluation>& h, long best) {
          progress.Update(static_cast<long>(h.size()), h[static_cast<size_t>(best)].J, h.back().phase);
        };
      fronts.push_back(TraceFront(std::move(problem), setup.options, pareto, threads, on_eval));
    }
    const auto comparison = CompareAtEqualEffort(fronts, 7);
    const nlohmann::json pj = ParetoJson(fronts, comparison, pareto);
    WriteFileAtomically(dir + "/front.csv", FrontCsv(fronts));
    WriteFileAtomically(dir + "/pareto.json", pj.dump(2) + "\n");
    if (figures) {
      std::vector<FrontSeries> series;
      const Params defaults;
      for (const auto& f : fronts) {
        FrontSeries s;
        s.label = f.controller == ControllerType::kPid ? "PID" : "AISMC";
        s.color = f.controller == ControllerType::kPid ? "#1f4e9e" : "#c0392b";
        for (const auto* p : f.Front()) s.front.push_back({p->set.effort, RadToDeg(p->set.rmse_rad)});
        for (const auto& p : f.points)
          if (!p.feasible || p.dominated) s.others.push_back({p.set.effort, RadToDeg(p.set.rmse_rad)});
        s.start = {f.start_set.effort, RadToDeg(f.start_set.rmse_rad)};
        bool paper = true;
        for (size_t i = 0; i < f.problem.gains.size(); ++i)
          paper = paper && f.start.x[i] == GetGain(*f.problem.gains[i], defaults.controller);
        s.start_label = paper ? "paper's gains" : "study's gains";
        series.push_back(s);
      }
      std::string scen;
      for (const auto& s : fronts.front().problem.scenarios) scen += (scen.empty() ? "" : " + ") + s.name;
      DrawFigure(ParetoFigure(series, "RMSE against effort, optimised fronts (" + scen + ", " +
                                          std::to_string(fronts.front().problem.seeds) + " seed(s) each)"),
                 dir, gnuplot);
    }
    std::string command_line = "tra pareto";
    for (const auto& a : args) command_line += " " + (a.find(' ') == std::string::npos ? a : "'" + a + "'");
    readme.command = command_line;
    if (study.command.count("regenerate")) readme.regenerate = study.command["regenerate"].as<std::string>();
    readme.pareto = pj;
    readme.figures = figures;
    WriteFileAtomically(dir + "/README.md", OptimisationReadme(readme));

    for (const auto& f : fronts) {
      out << "tra pareto: " << ControllerName(f.controller) << ": " << f.points.size() << " points, " << f.evaluations
          << " evaluations in " << Significant(f.wall_s, 4) << " s; study gains: RMSE " << Significant(RadToDeg(f.start_set.rmse_rad), 4)
          << " deg, effort " << Significant(f.start_set.effort, 6) << "\n";
      for (const auto& p : f.points)
        out << "  " << std::setw(2) << p.index << " " << std::left << std::setw(10) << p.kind << std::right
            << " RMSE " << Significant(RadToDeg(p.set.rmse_rad), 4) << " deg  effort " << Significant(p.set.effort, 6)
            << (p.feasible ? "" : "  infeasible") << (p.dominated ? "  dominated" : "") << "\n";
    }
    if (!comparison.empty()) {
      out << "at equal effort (RMSE deg):";
      for (const auto& f : fronts) out << " " << ControllerName(f.controller);
      out << "\n";
      for (const auto& row : comparison) {
        out << "  effort " << Significant(row.effort, 6);
        for (double r : row.rmse_rad) out << "  " << Significant(RadToDeg(r), 4);
        out << "\n";
      }
    }
    out << "wrote " << dir << "/front.csv, pareto.json, " << (figures ? "pareto.png/.svg, " : "") << "README.md\n";
    return kExitOk;
  } catch (const std::invalid_argument& e) {
    err << "tra pareto: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const StartFailure& e) {
    err << "tra pareto: " << e.what() << "\n";
    return kExitSolver;
  } catch (const report::GnuplotError& e) {
    err << "tra pareto: " << e.what() << " (or pass --no-figures)\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    err << "tra pareto: " << e.what() << "\n";
    return kExitFailure;
  }
}

int Optimize(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  po::options_description command = OptimizeCommandOptions();
  command.add(OptimizeOptionsDescription());
  try {
    OptimizeContext c = PrepareOptimize(args, command);
    if (c.study.command.count("help")) {
      out << kOptimizeUsage << "\n" << command << "\n" << ModelOptionsDescription() << "\n"
          << "Exit codes: 0 ok, 1 gnuplot missing or failed, or I/O error, 2 bad input, 3 the start gains fail.\n";
      return kExitOk;
    }
    Resolve(c, args, err);
    if (c.study.command.count("evaluate")) return EvaluateMode(c, c.study.command["evaluate"].as<std::string>(), out);
    if (!c.study.command.count("out")) throw UsageError("--out DIR is required");
    const std::string dir = c.study.command["out"].as<std::string>();
    EnsureWritableDir(dir);
    const bool figures = !c.study.command["no-figures"].as<bool>();
    const std::string gnuplot = c.study.command["gnuplot"].as<std::string>();
    if (figures) report::CheckGnuplot(gnuplot);

    const int threads = ResolveThreads(static_cast<int>(c.setup.options.threads));
    Progress progress(err, true, "tra optimize");
    ProgressFn on_eval;
    if (progress.enabled())
      on_eval = [&progress](const std::vector<Evaluation>& h, long best) {
        progress.Update(static_cast<long>(h.size()), h[static_cast<size_t>(best)].J, h.back().phase);
      };
    const OptimizationOutcome outcome = RunOptimization(c.problem, c.spec, c.plan, threads, on_eval);
    progress.Finish();

    std::vector<std::string> written;
    WriteOptimizeOutputs(c, outcome, dir, figures, gnuplot, written);

    const Evaluation& best = outcome.best_evaluation();
    out << "tra optimize: " << ControllerName(c.problem.controller) << ", " << c.problem.gains.size() << " gains over "
        << c.problem.scenarios.size() << " scenario(s) x " << c.problem.seeds << " seed(s) = " << c.problem.samples()
        << " simulations per evaluation, " << c.plan.main.algorithm
        << (c.plan.polish ? " then " + c.plan.polish_stage.algorithm : std::string()) << "\n";
    for (const auto& s : outcome.stages)
      out << "  " << s.phase << " " << s.algorithm << ": " << s.code_name << " after " << s.evaluations
          << " evaluations (" << s.computed << " simulated) in " << Significant(s.wall_s, 4) << " s\n";
    out << "  " << outcome.history.size() << " evaluations in " << Significant(outcome.wall_s, 4) << " s on " << outcome.threads
        << " thread(s): " << Significant(outcome.computed / outcome.wall_s, 4) << " evaluations/s, "
        << Significant(static_cast<double>(outcome.computed * c.problem.samples()) / outcome.wall_s, 4) << " simulations/s\n";
    out << "  J: " << FormatDouble(outcome.start().J) << " (start) -> " << FormatDouble(best.J) << " (evaluation "
        << best.index << ", " << best.phase << ")" << (best.feasible ? "" : "  NO FEASIBLE POINT FOUND") << "\n";
    PrintGainTable(out, c.problem, c.problem.start, best.x);
    PrintScenarioTable(out, c.problem, outcome.start(), best);
    long failed = 0;
    for (const auto& e : outcome.history) failed += e.failed > 0;
    if (failed) out << "  " << failed << " evaluation(s) had failed simulations (penalised; see history.csv)\n";
    out << "wrote into " << dir << ": ";
    for (size_t i = 0; i < written.size(); ++i) out << (i ? ", " : "") << written[i];
    out << "\nJ again: tra optimize " << dir << "/optimize.ini --evaluate " << dir << "/best.ini\n";
    if (!best.feasible) {
      err << "tra optimize: warning: no evaluated point met every constraint; best.ini holds the least violating one\n";
    }
    return kExitOk;
  } catch (const std::invalid_argument& e) {
    err << "tra optimize: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const StartFailure& e) {
    err << "tra optimize: " << e.what() << "\n";
    return kExitSolver;
  } catch (const report::GnuplotError& e) {
    err << "tra optimize: " << e.what() << " (or pass --no-figures)\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    err << "tra optimize: " << e.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace tra::cli
