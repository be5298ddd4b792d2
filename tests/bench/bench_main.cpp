// tra_bench: the work-precision benchmark of the simulation core against its performance targets.
//
//   tra_bench [options]               the sweep, printed as a table
//   tra_bench --report DIR [options]  the sweep, memory, throughput and the
//                                     callgrind profile, written to DIR/README.md
//
// See --help. Not a test: ctest only runs `--quick` as a smoke test.
#include <unistd.h>

#include <algorithm>
#include <tuple>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/callgrind.hpp"
#include "bench/measure.hpp"
#include "bench/profile.hpp"
#include "bench/report.hpp"
#include "bench/requirements_cost.hpp"
#include "bench/sensitivity.hpp"
#include "bench/sweep.hpp"
#include "bench/tolerance.hpp"
#include "sim/lanes/block.hpp"
#include "sim/simulator.hpp"

using namespace tra::bench;

namespace {

const char* kUsage =
    "usage: tra_bench [--report DIR] [--tolerance] [--sensitivity] [--requirements] [--quick] [--no-profile] [--min-time SEC] [--min-runs N] [--rounds N] [--quiet]\n"
    "\n"
    "Work-precision benchmark of the simulation core (src/sim) on the paper's Case 1 and Case 2, sampled and\n"
    "continuous (see reports/performance/README.md). Methods (the ids of the CSV files):\n"
    "  cvode_adams_exact    CVODE Adams, sim.hold=exact (the defaults)\n"
    "  cvode_adams_restart  CVODE Adams, sim.hold=restart (sampled mode only)\n"
    "  cvode_bdf_exact      CVODE BDF, sim.hold=exact\n"
    "  tra_dopri5           sim.method=dopri5 (the simulator's explicit Dormand-Prince 5(4))\n"
    "  rk4, dop853_fixed, odeint_dopri5\n"
    "                       the baselines: fixed-step RK4 and DOP853, Boost.Odeint's controlled dopri5\n"
    "\n"
    "  --report DIR   also measure memory, throughput (with `tra montecarlo studies/case1.ini` at its defaults,\n"
    "                 as a separate process, when tra is built), the default tolerances and the callgrind\n"
    "                 profile, and write DIR/README.md, DIR/figures/*.png|svg, DIR/data/*.csv\n"
    "  --tolerance    only the default-tolerance sweep over the accuracy suite's scenarios: its Markdown and CSV\n"
    "  --sensitivity  only the cost of runs with derivatives (sim.sensitivity, p = 1, 2, 4, 8) against plain runs,\n                 with the ratio per p against the target 1 + 0.6 p, met or not\n"
    "  --requirements only the cost of a study's requirements in a Monte Carlo run: the samples of\n"
    "                 studies/requirements.ini (mass.m uncertain) with and without its [requirements], the\n"
    "                 added fraction against the target (under 10 %)\n"
    "  --quick        smoke test: t_end 0.5 s, a few settings, a few runs, no profile\n"
    "  --no-profile   skip the callgrind profile (it needs valgrind)\n"
    "  --min-time S   timed seconds per point (default 0.6)\n"
    "  --min-runs N   timed runs per point, at least (default 15)\n"
    "  --rounds N     rounds the timed runs are spread over (default 3)\n"
    "  --quiet        no progress on stderr\n";

const char* kMonteCarloNote = "The `tra montecarlo` command was not measured in this run";
// The runs of the Monte Carlo targets (reports/performance, targets table).
constexpr long kMonteCarloTargetRuns = 300;   // per-simulation cost at the defaults, 1 thread
constexpr long kMonteCarloLargeRuns = 10000;  // wall time at the defaults, 2 threads

double NumberArg(int& i, int argc, char** argv) {
  if (i + 1 >= argc) throw std::invalid_argument(std::string(argv[i]) + " needs a value");
  char* end = nullptr;
  const double v = std::strtod(argv[++i], &end);
  if (end == argv[i] || *end != '\0' || !(v > 0)) throw std::invalid_argument(std::string(argv[i - 1]) + ": not a positive number: " + argv[i]);
  return v;
}

void PrintPoints(const std::vector<ScenarioResult>& results, const SweepOptions& opt) {
  for (const auto& r : results) {
    std::printf("== %s: references agree to %.2g (DOP853 %d vs %d) and %.2g (CVODE BDF); %ld events\n",
                r.scenario.id.c_str(), r.agree_dop853, opt.ref_substeps, opt.ref_check_substeps, r.agree_cvode,
                r.ref_events);
    std::printf("%-22s %-7s %10s %10s %10s %5s %8s %8s %8s %8s\n", "method", "setting", "error", "wall[ms]",
                "cpu[ms]", "runs", "steps", "rhs", "roots", "restarts");
    for (const auto& p : r.points)
      std::printf("%-22s %-7s %10.2e %10.3f %10.3f %5d %8ld %8ld %8ld %8ld\n", FamilyId(p.method.family),
                  p.method.SettingText().c_str(), p.error, 1e3 * p.wall_s.median, 1e3 * p.cpu_s.median, p.wall_s.n,
                  p.work.steps, p.work.rhs_evals, p.work.root_evals, p.work.restarts);
  }
}

int DumpCallgrind(int argc, char** argv) {
  const CallgrindProfile prof = ReadCallgrind(argv[2]);
  std::vector<const CallgrindProfile::Function*> fs;
  for (const auto& [n, f] : prof.functions) fs.push_back(&f);
  std::sort(fs.begin(), fs.end(), [](auto* a, auto* b) { return a->inclusive > b->inclusive; });
  std::printf("total %lld\n", prof.total);
  for (size_t i = 0; i < fs.size() && i < 80; ++i)
    std::printf("%12lld incl %12lld self %9lld calls  %s [%s]\n", fs[i]->inclusive, fs[i]->self, fs[i]->calls_in,
                fs[i]->name.substr(0, 100).c_str(), fs[i]->object.substr(fs[i]->object.rfind('/') + 1).c_str());
  if (argc >= 4)
    for (const auto& [caller, callees] : prof.edges)
      for (const auto& [callee, e] : callees)
        if (callee.find(argv[3]) != std::string::npos || caller.find(argv[3]) != std::string::npos)
          std::printf("EDGE %s -> %s: %lld calls, %lld Ir\n", caller.substr(0, 70).c_str(), callee.substr(0, 70).c_str(),
                      e.first, e.second);
  return 0;
}

#ifdef TRA_BENCH_TRA_EXECUTABLE
// The `tra montecarlo` command on Case 1 (studies/case1.ini), as a separate
// process: at its defaults and with CVODE Adams on 1 and 2 threads (three
// repeats each, the median kept: a single process run of a few seconds is at
// the mercy of one burst of load), then the 10,000 samples at the defaults
// on 2 threads once (about 25 s).
void MeasureMonteCarlo(const std::string& tra, bool verbose, ReportInput& in) {
  in.lanes = tra::ResolveLanes(0);
  tra::lanes::Isa isa;
  tra::lanes::KernelFor(in.lanes, &isa);
  in.lanes_isa = tra::lanes::IsaName(isa);
  struct Config {
    const char* method;  // empty: the default
    long runs;           // Adams costs about 5x a default run
  };
  MonteCarloCommand c;
  c.study = std::string(TRA_SOURCE_DIR) + "/studies/case1.ini";
  c.study_shown = "studies/case1.ini";
  auto run = [&](const char* what) {
    if (verbose)
      std::fprintf(stderr, "tra montecarlo %s --mc.runs=%ld --mc.threads=%d%s%s\n", c.study_shown.c_str(), c.runs,
                   c.threads, *what ? " --sim.method=" : "", what);
    return MeasureMonteCarloCommand(tra, c);
  };
  for (const Config cfg : {Config{"", kMonteCarloTargetRuns}, Config{"adams", 200}}) {
    c.method = cfg.method;
    c.runs = cfg.runs;
    for (int threads : {1, 2}) {
      c.threads = threads;
      std::vector<CommandThroughput> repeats;
      for (int rep = 0; rep < 3; ++rep) {
        repeats.push_back(run(cfg.method));
        if (!repeats.back().ok) break;
      }
      if (!repeats.back().ok) {
        in.montecarlo.push_back(repeats.back());
        return;
      }
      std::sort(repeats.begin(), repeats.end(),
                [](const CommandThroughput& a, const CommandThroughput& b) { return a.seconds < b.seconds; });
      in.montecarlo.push_back(repeats[1]);
    }
  }
  // One run at a time on 1 thread, against the default's lanes (the median of three).
  c.method = "";
  c.threads = 1;
  c.runs = kMonteCarloTargetRuns;
  c.lanes = "1";
  {
    std::vector<CommandThroughput> repeats;
    for (int rep = 0; rep < 3 && (repeats.empty() || repeats.back().ok); ++rep) repeats.push_back(run(""));
    std::sort(repeats.begin(), repeats.end(),
              [](const CommandThroughput& a, const CommandThroughput& b) { return a.seconds < b.seconds; });
    in.montecarlo_scalar = repeats[repeats.size() / 2];
  }
  c.runs = kMonteCarloLargeRuns;
  c.threads = 2;
  c.lanes = "";
  in.montecarlo_large = run("");
  c.lanes = "1";
  in.montecarlo_large_scalar = run("");
  // The Sobol study of reports/robustness (8 inputs, N = 1024) and a robust design, with and without lanes.
  MonteCarloCommand sobol;
  sobol.study = std::string(TRA_SOURCE_DIR) + "/studies/robustness.ini";
  sobol.study_shown = "studies/robustness.ini";
  sobol.runs = 10240;
  sobol.threads = 2;
  sobol.extra = {"--mc.sensitivity=sobol"};
  MonteCarloCommand robust;
  robust.subcommand = "optimize";
  robust.study = std::string(TRA_SOURCE_DIR) + "/reports/optimisation/aismc_robust.ini";
  robust.study_shown = "reports/optimisation/aismc_robust.ini";
  robust.threads = 2;
  for (auto [command, with, without] : {std::tuple{&sobol, &in.sobol, &in.sobol_scalar},
                                        std::tuple{&robust, &in.robust, &in.robust_scalar}}) {
    if (verbose) std::fprintf(stderr, "tra %s %s (lanes auto, then 1)\n", command->subcommand.c_str(), command->study_shown.c_str());
    *with = MeasureMonteCarloCommand(tra, *command);
    command->lanes = "1";
    *without = MeasureMonteCarloCommand(tra, *command);
  }
}
#endif
}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc >= 2 && !std::strcmp(argv[1], "--profile-child")) return ProfileChild(argc, argv);
    if (argc >= 2 && !std::strcmp(argv[1], "--memory-child")) return MemoryChild(argc, argv);
    if (argc >= 3 && !std::strcmp(argv[1], "--dump-callgrind")) return DumpCallgrind(argc, argv);

    SweepOptions opt;
    std::string report_dir;
    bool profile = true;
    bool tolerance_only = false;
    bool sensitivity_only = false;
    bool requirements_only = false;
    bool min_time_set = false, min_runs_set = false, rounds_set = false;
    std::string command = "tra_bench";
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--help" || a == "-h") {
        std::fputs(kUsage, stdout);
        return 0;
      } else if (a == "--report") {
        if (i + 1 >= argc) throw std::invalid_argument("--report needs a folder");
        report_dir = argv[++i];
        command += " --report " + report_dir;
        continue;
      } else if (a == "--tolerance") {
        tolerance_only = true;
      } else if (a == "--sensitivity") {
        sensitivity_only = true;
      } else if (a == "--requirements") {
        requirements_only = true;
      } else if (a == "--quick") {
        opt.quick = true;
      } else if (a == "--no-profile") {
        profile = false;
      } else if (a == "--quiet") {
        opt.verbose = false;
      } else if (a == "--min-time") {
        opt.min_time = NumberArg(i, argc, argv);
        min_time_set = true;
        command += " --min-time " + std::string(argv[i]);
        continue;
      } else if (a == "--min-runs") {
        opt.min_runs = static_cast<int>(NumberArg(i, argc, argv));
        min_runs_set = true;
        command += " --min-runs " + std::string(argv[i]);
        continue;
      } else if (a == "--rounds") {
        opt.rounds = static_cast<int>(NumberArg(i, argc, argv));
        rounds_set = true;
        command += " --rounds " + std::string(argv[i]);
        continue;
      } else {
        std::fprintf(stderr, "tra_bench: unknown option '%s'\n%s", a.c_str(), kUsage);
        return 2;
      }
      command += " " + a;
    }
    if (opt.quick) {
      opt.t_end = 0.5;
      if (!min_time_set) opt.min_time = 0.005;
      if (!min_runs_set) opt.min_runs = 1;
      if (!rounds_set) opt.rounds = 1;
      profile = false;
    }

    if (requirements_only) {
      std::fputs(RequirementsCostSection(MeasureRequirementsCost(opt.quick, opt.verbose)).c_str(), stdout);
      return 0;
    }
    if (sensitivity_only) {
      std::fputs(SensitivitySection(MeasureSensitivityCost(opt.quick, opt.verbose)).c_str(), stdout);
      return 0;
    }
    if (tolerance_only) {
      const ToleranceSweep sweep = RunToleranceSweep(opt.quick, opt.verbose);
      std::fputs((ToleranceSection(sweep) + "```\n" + ToleranceCsv(sweep) + "```\n").c_str(), stdout);
      return 0;
    }
    const double t0 = WallSeconds();
    ReportInput in;
    in.machine = CollectMachineInfo();
    in.sweep = opt;
    in.command = "build/tests/bench/" + command;
    if (!report_dir.empty()) {
      // Memory first, in fresh processes.
      const double long_end = opt.quick ? 2.0 : 100.0;
      for (bool continuous : {false, true})
        for (double t_end : {opt.t_end, long_end}) {
          if (opt.verbose) std::fprintf(stderr, "memory: %s, t_end %g\n", continuous ? "continuous" : "sampled", t_end);
          in.memory.push_back(MeasureMemory(continuous, t_end));
        }
    }
    in.results = RunSweep(opt);
    if (report_dir.empty()) {
      PrintPoints(in.results, opt);
      return 0;
    }
    in.tolerance = RunToleranceSweep(opt.quick, opt.verbose);
    in.sensitivity = MeasureSensitivityCost(opt.quick, opt.verbose);
    const long runs = opt.quick ? 4 : 200;
    for (int threads : {1, 2}) {
      if (opt.verbose) std::fprintf(stderr, "throughput: %d thread(s)\n", threads);
      in.throughput.push_back(MeasureThroughput(threads, runs, opt.t_end));
    }
    if (profile) {
      char tmpl[] = "/tmp/tra_bench_callgrind_XXXXXX";
      const char* work = mkdtemp(tmpl);
      if (!work) throw std::runtime_error("mkdtemp failed");
      for (const ProfileConfig& c : ProfileConfigs(opt.quick)) {
        if (opt.verbose)
          std::fprintf(stderr, "callgrind: case %d %s %s %s\n", c.case_number, c.continuous ? "continuous" : "sampled",
                       FamilyId(c.method.family), c.method.SettingText().c_str());
        in.profiles.push_back(RunProfile(c, 3, work));
        if (!in.profiles.back().ok && opt.verbose)
          std::fprintf(stderr, "  not profiled: %s\n", in.profiles.back().message.c_str());
      }
      rmdir(work);
    } else {
      ProfileResult none;
      none.message = opt.quick ? "skipped in quick mode" : "skipped (--no-profile)";
      in.profiles.push_back(none);
    }
    in.montecarlo_note = kMonteCarloNote;
    if (opt.quick) in.montecarlo_note += " (quick mode: the smoke test stays within this program)";
#ifndef TRA_BENCH_TRA_EXECUTABLE
    if (!opt.quick) in.montecarlo_note += " (the `tra` program was not built with the benchmark)";
#else
    if (!opt.quick) MeasureMonteCarlo(TRA_BENCH_TRA_EXECUTABLE, opt.verbose, in);
#endif
    in.machine.loadavg_end = ReadLoadavg();
    in.seconds = WallSeconds() - t0;
    WriteReport(report_dir, in);
    if (opt.verbose) std::fprintf(stderr, "wrote %s/README.md (%.0f s)\n", report_dir.c_str(), in.seconds);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tra_bench: %s\n", e.what());
    return 1;
  }
}
