#include "bench/profile.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <sstream>
#include <stdexcept>

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define TRA_BENCH_HAVE_CALLGRIND 1
#else
#define CALLGRIND_ZERO_STATS
#define CALLGRIND_DUMP_STATS
#define TRA_BENCH_HAVE_CALLGRIND 0
#endif

#include "bench/callgrind.hpp"
#include "bench/measure.hpp"
#include "base/parallel.hpp"
#include "sim/simulator.hpp"

namespace tra::bench {

std::vector<ProfileConfig> ProfileConfigs(bool quick) {
  std::vector<ProfileConfig> out;
  const double def = DefaultRtol();  // the model's default tolerance
  // Sampled Case 1 at the loosest tolerance: one step per sample, error ~1e-7 (the 1e-6 target point).
  out.push_back({1, false, {Family::kCvodeAdamsExact, 1e-4}});
  if (!quick) {
    out.push_back({1, false, {Family::kCvodeAdamsExact, def}});  // sampled Case 1 at the default tolerance
    out.push_back({1, false, {Family::kCvodeAdamsRestart, 1e-4}});  // restart at every sample (rtol 1e-4)
    out.push_back({1, false, {Family::kCvodeAdamsRestart, def}});  // restart at every sample (default tolerance)
  }
  out.push_back({1, true, {Family::kCvodeAdamsExact, 1e-8}});  // continuous Case 1 near the 1e-9 rad target
  if (!quick) out.push_back({1, true, {Family::kCvodeAdamsExact, def}});  // continuous, the default tolerance
  out.push_back({1, false, {Family::kSimDopri5, def}});  // sim.method=dopri5, sampled, the default tolerance
  out.push_back({1, true, {Family::kSimDopri5, 1e-9}});  // sim.method=dopri5, continuous, near the 1e-9 rad target
  out.push_back({1, false, {Family::kRk4, 1}});  // baseline: RK4, one step per sample (error ~3e-14)
  if (!quick) out.push_back({1, true, {Family::kDopri5, 1e-9}});  // baseline: odeint dopri5 in continuous mode
  return out;
}

namespace {

Family FamilyFromId(const std::string& id) {
  for (Family f : AllFamilies())
    if (id == FamilyId(f)) return f;
  throw std::invalid_argument("unknown method family " + id);
}

// The compiled kernels of src/sim/cvode/serial_ops.cpp that replace the entries of
// the serial N_Vector's table (functions of an anonymous namespace there, so
// named "tra::(anonymous namespace)::NAME(...)" by callgrind; no other
// function of the program has these names in an anonymous namespace of tra).
bool IsCompiledVectorKernel(const std::string& fname) {
  static const std::string prefix = "tra::(anonymous namespace)::";
  static const char* const kKernels[] = {
      "LinearSumKernel", "LinearSum", "Const", "Prod", "Div", "ScaleKernel", "Scale", "Abs", "Inv", "AddConst",
      "DotProd", "MaxNorm", "WSqrSum", "WSqrSumMask", "WrmsNorm", "WrmsNormMask", "Min", "WL2Norm", "L1Norm",
      "Compare", "InvTest", "LinearCombination", "ScaleAddMulti", "DotProdMulti", "LinearSumVectorArray",
      "ScaleVectorArray", "ConstVectorArray", "WrmsNormVectorArray", "WrmsNormMaskVectorArray",
      "ScaleAddMultiVectorArray", "LinearCombinationVectorArray"};
  if (fname.compare(0, prefix.size(), prefix) != 0) return false;
  const size_t paren = fname.find('(', prefix.size());
  if (paren == std::string::npos) return false;
  const std::string name = fname.substr(prefix.size(), paren - prefix.size());
  for (const char* k : kKernels)
    if (name == k) return true;
  return false;
}

std::string Num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

}  // namespace

int ProfileChild(int argc, char** argv) {
  if (argc < 7) {
    std::fprintf(stderr, "usage: tra_bench --profile-child CASE sampled|continuous FAMILY SETTING RUNS\n");
    return 2;
  }
  const Scenario sc = MakeScenario(std::atoi(argv[2]), std::strcmp(argv[3], "continuous") == 0);
  const MethodSpec m{FamilyFromId(argv[4]), std::atof(argv[5])};
  const int runs = std::atoi(argv[6]);
  Runner runner(sc);
  runner.Run(m, false);  // warm-up: creates the integrator
  CALLGRIND_ZERO_STATS;
  RunOutput o;
  for (int i = 0; i < runs; ++i) o = runner.Run(m, false);
  CALLGRIND_DUMP_STATS;
  std::printf("%ld %ld %ld %ld %ld\n", o.steps, o.rhs_evals, o.root_evals, o.restarts, o.events);
  return o.ok ? 0 : 1;
}

ProfileResult RunProfile(const ProfileConfig& config, int runs, const std::string& work_dir) {
  ProfileResult r;
  r.config = config;
  r.runs = runs;
  if (!TRA_BENCH_HAVE_CALLGRIND) {
    r.message = "built without valgrind/callgrind.h";
    return r;
  }
  if (!ProgramExists("valgrind")) {
    r.message = "valgrind is not installed (Debian: apt-get install valgrind)";
    return r;
  }
  const std::string name = std::to_string(config.case_number) + (config.continuous ? "c" : "s") + "_" +
                           FamilyId(config.method.family) + "_" + config.method.SettingText();
  const std::string out = work_dir + "/" + name + ".out";
  std::string counters;
  try {
    counters = RunProgram({"valgrind", "--tool=callgrind", "--callgrind-out-file=" + out, "--collect-atstart=no",
                           "--toggle-collect=tra::bench::Runner::Run*", SelfExecutable(), "--profile-child",
                           std::to_string(config.case_number), config.continuous ? "continuous" : "sampled",
                           FamilyId(config.method.family), Num(config.method.setting), std::to_string(runs)},
                          out + ".log");
  } catch (const std::exception& e) {
    r.message = e.what();
    return r;
  }
  std::istringstream is(counters);
  is >> r.work.steps >> r.work.rhs_evals >> r.work.root_evals >> r.work.restarts >> r.work.events;
  // The dump of CALLGRIND_DUMP_STATS is the first part: out.1.
  CallgrindProfile prof;
  try {
    prof = ReadCallgrind(out + ".1");
  } catch (const std::exception& e) {
    r.message = e.what();
    return r;
  }
  std::remove((out + ".1").c_str());
  std::remove(out.c_str());
  std::remove((out + ".log").c_str());

  const double n = runs;
  if (!IsCvode(config.method.family)) {
    // Total only: the baselines (the whole Runner::Run) and tra dopri5 (the
    // simulation call, as for CVODE).
    r.total = prof.InclusiveOf({config.method.family == Family::kSimDopri5 ? "tra::Simulator::Run("
                                                                            : "tra::bench::Runner::Run("}) /
              n;
    r.ok = true;
    return r;
  }
  r.total = prof.InclusiveOf({"tra::Simulator::Run("}) / n;
  r.rhs = prof.InclusiveOf({"tra::(anonymous namespace)::SampledRhs(", "tra::(anonymous namespace)::ContinuousRhs("}) / n;
  r.roots =
      prof.InclusiveOf({"tra::(anonymous namespace)::SampledRoots(", "tra::(anonymous namespace)::ContinuousRoots("}) / n;
  r.interpolation = prof.InclusiveOf({"CVodeGetDky"}) / n;
  r.reinit = prof.InclusiveOf({"CVodeReInit"}) / n;
  const auto it = prof.functions.find("CVode");
  const double cvode_call = it == prof.functions.end() ? 0.0 : it->second.inclusive / n;
  // The wrapper and the simulator: every SUNDIALS call they make.
  const std::vector<std::string> wrapper = {"tra::CvodeIntegrator::", "tra::Simulator::"};
  const double dky_from_wrapper = prof.CallsFrom(wrapper, {"CVodeGetDky"}) / n;
  const double dky_inside = r.interpolation - dky_from_wrapper;
  r.cvode_step = cvode_call - r.rhs - r.roots - dky_inside;
  const double api_from_wrapper = prof.CallsFrom(wrapper, {"CVode", "N_V", "SUN"}) / n;
  r.cvode_other = api_from_wrapper - cvode_call - r.reinit - dky_from_wrapper;
  r.simulator = r.total - r.rhs - r.roots - r.interpolation - r.reinit - r.cvode_step - r.cvode_other;
  // The vector operations: SUNDIALS' generic N_V* functions (dispatchers
  // through the table, and any serial kernel still called) and the
  // project's compiled kernels they dispatch to.
  r.nvector = 0;
  for (const auto& [fname, f] : prof.functions) {
    if (fname.rfind("N_V", 0) == 0) r.nvector += f.self / n;
    if (IsCompiledVectorKernel(fname)) {
      r.nvector += f.self / n;
      r.nvector_kernels += f.self / n;
    }
  }
  r.pow_calls = prof.InclusiveOf({"pow"}) / n;
  // Exact names (N_VScale is not N_VScaleAddMulti). The generic N_V*
  // functions include the compiled kernel they call.
  for (const char* name : {"SUNNonlinSolSolve", "cvRescale", "CVodeGetDky", "SUNRpowerR", "N_VLinearSum",
                           "N_VScale", "N_VWrmsNorm", "N_VScaleAddMulti", "N_VLinearCombination", "N_VConst"}) {
    const auto f = prof.functions.find(name);
    r.parts.emplace_back(name, f == prof.functions.end() ? 0.0 : f->second.inclusive / n);
  }
  // The error weights: the simulator's one loop, called by CVODE (CVodeWFtolerances) in place of cvEwtSet.
  r.parts.emplace_back("ErrorWeights", prof.InclusiveOf({"tra::(anonymous namespace)::ErrorWeights("}) / n);
  r.ok = true;
  return r;
}

// ---------------------------------------------------------------------------

int MemoryChild(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: tra_bench --memory-child sampled|continuous T_END\n");
    return 2;
  }
  Params p;
  if (std::strcmp(argv[2], "continuous") == 0) {
    p.controller.sample_time = 0.0;
    p.sensor.noise_std_deg = 0.0;
  }
  p.sim.t_end = std::atof(argv[3]);
  Simulator sim;
  const SimResult warm = sim.Run(p);  // creates the integrator
  ResetHeapPeak();
  const HeapCounters before = ReadHeapCounters();
  const SimResult r = sim.Run(p);
  const HeapCounters after = ReadHeapCounters();
  std::printf("%d %ld %ld %ld %ld %ld %zu\n", (warm.ok() && r.ok()) ? 1 : 0, after.calls - before.calls,
              after.peak_bytes - before.live_bytes, after.live_bytes - before.live_bytes, PeakRssKb(), r.stats.steps,
              r.events.size());
  return 0;
}

MemoryResult MeasureMemory(bool continuous, double t_end) {
  MemoryResult m;
  m.continuous = continuous;
  m.t_end = t_end;
  try {
    const std::string out =
        RunProgram({SelfExecutable(), "--memory-child", continuous ? "continuous" : "sampled", Num(t_end)});
    std::istringstream is(out);
    int ok = 0;
    is >> ok >> m.heap_calls >> m.heap_peak >> m.heap_retained >> m.rss_kb >> m.steps >> m.events;
    m.ok = ok == 1 && static_cast<bool>(is);
    if (!m.ok) m.message = "the child run failed";
    if (!HeapCountingAvailable()) m.heap_calls = m.heap_peak = m.heap_retained = -1;
  } catch (const std::exception& e) {
    m.message = e.what();
  }
  return m;
}

CommandThroughput MeasureMonteCarloCommand(const std::string& tra, const MonteCarloCommand& c) {
  CommandThroughput r;
  r.threads = c.threads;
  r.runs = c.runs;
  r.method = c.method;
  r.lanes = c.lanes;
  r.study = c.study_shown;
  if (tra.empty() || access(tra.c_str(), X_OK) != 0) {
    r.message = "the tra executable was not built (" + (tra.empty() ? std::string("no path") : tra) + ")";
    return r;
  }
  char tmpl[] = "/tmp/tra_bench_mc_XXXXXX";
  const char* dir = mkdtemp(tmpl);
  if (!dir) {
    r.message = "mkdtemp failed";
    return r;
  }
  const std::string out = std::string(dir) + "/study";
  const bool mc = c.subcommand == "montecarlo";
  std::vector<std::string> args = {tra, c.subcommand};
  if (!c.study.empty()) args.push_back(c.study);
  if (mc) {
    args.push_back("--mc.runs=" + std::to_string(c.runs));
    args.push_back("--mc.threads=" + std::to_string(c.threads));
  }
  if (!c.method.empty()) args.push_back("--sim.method=" + c.method);
  if (!c.lanes.empty()) args.push_back("--sim.lanes=" + c.lanes);
  args.insert(args.end(), c.extra.begin(), c.extra.end());
  if (mc) args.insert(args.end(), {"--no-report", "--no-progress"});
  else args.push_back("--no-figures");  // its progress goes to the captured stderr
  args.push_back("--out");
  args.push_back(out);
  // As shown: "tra", the study as the report names it, "DIR" for the folder.
  r.command = "tra";
  for (size_t i = 1; i < args.size(); ++i)
    r.command += " " + (i == args.size() - 1 ? std::string("DIR") : (args[i] == c.study ? c.study_shown : args[i]));
  const double c0 = ProcessCpuSeconds(CpuOf::kChildren);
  const double t0 = WallSeconds();
  try {
    RunProgram(args, std::string(dir) + "/stderr.txt");
    r.seconds = WallSeconds() - t0;
    r.cpu_seconds = ProcessCpuSeconds(CpuOf::kChildren) - c0;
    r.ok = true;
  } catch (const std::exception& e) {
    r.message = e.what();
  }
  // Clean up: the study folder holds a few small files.
  RunProgram({"rm", "-rf", "--", dir});
  return r;
}

ThroughputResult MeasureThroughput(int threads, long runs, double t_end) {
  ThroughputResult r;
  r.threads = threads;
  r.runs = runs;
  std::vector<std::unique_ptr<Simulator>> sims;
  for (int i = 0; i < threads; ++i) sims.push_back(std::make_unique<Simulator>());
  Params base;
  base.sim.t_end = t_end;
  // Warm-up: every worker's integrator exists before the clock starts.
  ParallelFor(threads, threads, [&](long, int w) { sims[static_cast<size_t>(w)]->Run(base); });
  const double t0 = WallSeconds();
  const double c0 = ProcessCpuSeconds();
  ParallelFor(runs, threads, [&](long i, int w) {
    Params p = base;
    p.sensor.seed = static_cast<std::uint64_t>(i + 1);
    sims[static_cast<size_t>(w)]->Run(p);
  });
  r.seconds = WallSeconds() - t0;
  r.cpu_seconds = ProcessCpuSeconds() - c0;
  return r;
}

}  // namespace tra::bench
