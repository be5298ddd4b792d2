#include "montecarlo/command.hpp"

#include <csignal>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "base/errors.hpp"
#include "base/files.hpp"
#include "base/folder_lock.hpp"
#include "base/format.hpp"
#include "base/parallel.hpp"
#include "montecarlo/merge.hpp"
#include "montecarlo/report.hpp"
#include "montecarlo/subset.hpp"
#include "plot/gnuplot.hpp"

namespace tra::montecarlo {
namespace {

using Mode = CommandRequest::Mode;

const char* kCrosscheckFailedText =
    "tra montecarlo: the cross-check with CVODE differs beyond the accuracy contract (summary.json: crosscheck)\n";

CommandResult StudyOrResume(const Study& given, const CommandRequest& request, parallel::Comm& comm) {
  if (given.mc.estimator == Estimator::kSubset) {
    if (request.mode == Mode::kResume)
      throw UsageError("--resume and mc.estimator=subset exclude each other: a subset simulation keeps no "
                       "checkpoint; run the study again");
    CommandResult result;
    if (!comm.root()) return result;  // one process: the levels are evaluated on its threads
    EnsureWritableDir(request.dir);
    result.out = RunSubsetCommand(given, request.dir, ResolveThreads(given.mc.threads), request.report);
    return result;
  }
  Study study = given;
  EngineOptions options;
  options.resume = request.mode == Mode::kResume;
  options.out_dir = request.dir;
  options.interrupt_after = request.interrupt_after;
  if (comm.root()) EnsureWritableDir(options.out_dir);
  options.threads = ResolveThreads(study.mc.threads);
  options.progress = request.progress;
  options.progress_stream = request.progress_stream;
  bool report = request.report, figures = request.figures;
  if (options.resume && comm.root()) {  // as the study was started, unless switched off now
    const nlohmann::json cp = ReadCheckpoint(options.out_dir);
    report = report && cp.value("report", true);
    figures = figures && cp.value("figures", true);
    if (cp.contains("shard")) {  // a shard's study.ini is the study's: which shard it is, the checkpoint says
      study.mc.shard = cp["shard"]["shard"].get<std::uint64_t>();
      study.mc.shards = cp["shard"]["shards"].get<std::uint64_t>();
    }
  }
  std::uint64_t shard[2] = {study.mc.shard, study.mc.shards};  // to the other ranks
  comm.Broadcast(shard[0]);
  comm.Broadcast(shard[1]);
  study.mc.shard = shard[0];
  study.mc.shards = shard[1];
  if (study.mc.shards) report = figures = false;  // a shard is merged, then reported
  options.report = report;
  options.figures = figures;
  if (report && figures && comm.root()) plot::CheckGnuplot(request.gnuplot);  // before the work, not after
  CommandResult result;
  result.study = RunStudy(study, options, comm);
  const EngineResult& run = *result.study;
  if (run.interrupted) {
    result.verdict = CommandResult::Verdict::kInterrupted;
    result.signal = run.signal ? run.signal : SIGINT;
    if (comm.root()) result.err = InterruptionText(study, run, options.out_dir);
    return result;
  }
  if (!comm.root()) return result;
  if (study.mc.shards) {
    result.out = ShardText(study, run, options.out_dir);
    return result;
  }
  std::ostringstream out;
  out << ConsoleSummary(study, run.summary) << "wrote " << options.out_dir
      << "/runs.csv, summary.json, envelope.csv, study.ini\n";
  if (report) WriteReport(study, options.out_dir, {figures, request.gnuplot}, out);
  result.out = out.str();
  if (run.summary.crosscheck && !run.summary.crosscheck->passed()) {
    result.verdict = CommandResult::Verdict::kCrosscheckFailed;
    result.err = kCrosscheckFailedText;
  }
  return result;
}

}  // namespace

std::string FolderStudyFile(const CommandRequest& request, const std::string& study_file,
                            const std::vector<config::Setting>& command_line) {
  const std::string flag = request.mode == Mode::kResume   ? "resume"
                           : request.mode == Mode::kReplay ? "replay"
                           : request.mode == Mode::kMerge  ? "merge"
                                                           : "report";
  const std::string& dir = request.dir;
  if (dir.empty()) throw UsageError("--" + flag + " needs a folder");
  if (!study_file.empty())
    throw UsageError("--" + flag + " uses " + dir + "/" + kStudyIni + ": no study file may be given");
  for (const config::Setting& s : command_line)
    if (s.key != "mc.threads" && s.key != "mc.checkpoint_runs" && s.key != "mc.checkpoint_s" && s.key != "sim.lanes")
      throw UsageError("--" + flag + " uses DIR/study.ini as it is: --" + s.key +
                       " cannot be changed (only --mc.threads, --mc.checkpoint_runs, --mc.checkpoint_s, --sim.lanes "
                       "and the output switches)");
  const std::string path = dir + "/" + kStudyIni;
  if (!std::filesystem::exists(path))
    throw UsageError("--" + flag + " " + dir + ": no " + kStudyIni + " there (not a study folder)");
  return path;
}

CommandResult RunCommand(const Study& study, const CommandRequest& request, parallel::Comm& comm) {
  if (request.mode == Mode::kStudy || request.mode == Mode::kResume) return StudyOrResume(study, request, comm);
  if (study.mc.estimator == Estimator::kSubset) {
    const std::string flag = request.mode == Mode::kReplay ? "--replay" : request.mode == Mode::kMerge ? "--merge" : "--report";
    throw UsageError(flag + " and mc.estimator=subset exclude each other: a subset simulation writes its runs.csv, "
                     "summary.json and report.md when it runs");
  }
  CommandResult result;
  if (!comm.root()) return result;
  if (request.mode == Mode::kReplay) {
    LockFolderForReading(request.dir);  // refused while a study writes into it
    result.replay = Replay(study, request.dir, request.replay_run, request.replay_out);
    result.out = ReplayText(*result.replay, request.replay_run, request.dir);
    if (!result.replay->recorded_rows.empty() && !result.replay->matches) {
      result.verdict = CommandResult::Verdict::kReplayDiffers;
      result.err = ReplayMismatchText(*result.replay, request.replay_run);
    }
    return result;
  }
  std::ostringstream out;
  if (request.mode == Mode::kMerge) {
    const std::vector<Shard> shards = CheckShards(study, request.merge, request.dir);
    if (request.report && request.figures) plot::CheckGnuplot(request.gnuplot);  // before the work, not after
    const StudySummary summary = MergeShards(study, shards, request.dir, ResolveThreads(study.mc.threads));
    out << ConsoleSummary(study, summary) << "merged " << shards.size() << " shards into " << request.dir
        << "; wrote " << request.dir << "/runs.csv, summary.json, envelope.csv, study.ini\n";
    if (request.report) WriteReport(study, request.dir, {request.figures, request.gnuplot}, out);
    result.out = out.str();
    if (summary.crosscheck && !summary.crosscheck->passed()) {
      result.verdict = CommandResult::Verdict::kCrosscheckFailed;
      result.err = kCrosscheckFailedText;
    }
    return result;
  }
  LockFolderForWriting(request.dir);  // the report is written into the study folder
  WriteReport(study, request.dir, {request.figures, request.gnuplot}, out);
  result.out = out.str();
  return result;
}

std::string ConsoleSummary(const Study& study, const StudySummary& summary) {
  std::ostringstream out;
  const PerformanceSummary perf = summary.performance.value_or(PerformanceSummary());
  out << "tra montecarlo: " << study.mc.runs << " runs x " << study.mc.controllers.size() << " controllers, "
      << Significant(perf.wall_s, 4)
      << (perf.shards ? " s wall summed over " + std::to_string(perf.shards) + " shards (per process "
                      : std::string(" s wall (this session "))
      << Significant(perf.runs_per_s, 4) << " runs/s, "
      << Significant(perf.simulations_per_s, 4) << " simulations/s on " << perf.threads_per_rank << " thread(s) x "
      << perf.ranks << " rank(s), " << perf.lanes << " lane(s))\n";
  out << std::left << std::setw(8) << "control" << std::right << std::setw(7) << "ok" << std::setw(8) << "faults"
      << std::setw(8) << "failed" << std::setw(26) << "P(fail) [95% Wilson]" << std::setw(30)
      << "rmse_deg mean [95% CI]" << std::setw(10) << "p95" << std::setw(10) << "max" << "\n";
  for (const ControllerSummary& s : summary.controllers) {
    const FailureSummary& f = s.failure;
    const MetricSummary& r = s.metrics[kRmseDeg];
    const std::string p = Significant(f.probability, 3) + " [" + Significant(f.wilson95.lo, 3) + ", " +
                          Significant(f.wilson95.hi, 3) + "]";
    const std::string m = Significant(r.mean, 4) + " [" + Significant(r.ci95_mean.lo, 4) + ", " +
                          Significant(r.ci95_mean.hi, 4) + "]";
    out << std::left << std::setw(8) << s.name << std::right << std::setw(7) << s.ok << std::setw(8) << s.faults.count
        << std::setw(8) << f.failed << std::setw(26) << p << std::setw(30) << m << std::setw(10)
        << Significant(r.p95, 4) << std::setw(10) << (r.max ? Significant(r.max->value, 4) : std::string("-")) << "\n";
  }
  for (const ControllerSummary& s : summary.controllers) {
    const LostControlSummary& l = s.lost_control;
    out << "lost control " << s.name << ": " << l.count << " of " << l.of_completed << " completed runs, P "
        << Significant(l.probability, 3) << " [" << Significant(l.wilson95.lo, 3) << ", "
        << Significant(l.wilson95.hi, 3) << "]\n";
  }
  for (const ControllerSummary& s : summary.controllers)
    for (const RequirementSummary& r : s.requirements)
      out << "requirement " << r.name << " (" << r.formula << ") " << s.name << ": violated by " << r.violations
          << " of " << r.runs << " runs, P(rho < 0) " << Significant(r.p_violation, 3) << " ["
          << Significant(r.p_violation_ci.lo, 3) << ", " << Significant(r.p_violation_ci.hi, 3) << "], rho p5 "
          << Significant(r.p5, 4) << ", p50 " << Significant(r.p50, 4) << ", p95 " << Significant(r.p95, 4) << "\n";
  for (const PairSummary& pair : summary.paired) {
    const PairedMetric& d = pair.metrics[kRmseDeg];
    out << "paired " << pair.difference << " rmse_deg: mean " << Significant(d.mean, 4) << " ["
        << Significant(d.ci95_mean.lo, 4) << ", " << Significant(d.ci95_mean.hi, 4) << "], " << pair.other
        << " better in " << Significant(100 * d.fraction_other_better, 4) << " % of " << d.n << " samples\n";
  }
  if (summary.most_influential)
    out << "most influential input on rmse_deg: " << summary.most_influential->input << " (Spearman rho "
        << Significant(summary.most_influential->rho, 3) << ", " << summary.most_influential->controller << ")\n";
  if (summary.crosscheck) out << CrosscheckText(*summary.crosscheck) << "\n";
  return out.str();
}

std::string ReplayText(const ReplayResult& r, std::uint64_t run, const std::string& dir) {
  std::string out = r.rows;
  for (const auto& d : r.controller_dirs)
    out += "wrote " + d + "/trajectory.csv, summary.json and study.ini (tra simulate " + d +
           "/study.ini reproduces it)\n";
  if (r.recorded_rows.empty())
    return out + "run " + std::to_string(run) + " has no row in " +
           (r.recorded_file.empty() ? dir + "/runs.csv" : r.recorded_file) + " to compare with\n";
  if (r.matches) out += "run " + std::to_string(run) + ": the replay equals its rows in " + r.recorded_file + "\n";
  return out;
}

std::string ReplayMismatchText(const ReplayResult& r, std::uint64_t run) {
  return "tra montecarlo: the replay of run " + std::to_string(run) + " differs from its rows in " + r.recorded_file +
         ":\nrecorded:\n" + r.recorded_rows + "replayed:\n" + r.rows;
}

std::string ShardText(const Study& study, const EngineResult& result, const std::string& dir) {
  const RunRange r = ShardRange(study);
  std::ostringstream out;
  out << "tra montecarlo: shard " << study.mc.shard << "/" << study.mc.shards << ": runs " << r.first << ".."
      << r.end - 1 << " of " << study.mc.runs << " x " << study.mc.controllers.size() << " controllers done ("
      << result.runs_done - r.first << " runs)\n"
      << "wrote " << dir << "/runs.csv (these runs), shard.json, study.ini; no statistics: once all "
      << study.mc.shards << " shards are done, tra montecarlo --merge DIR_1 ... DIR_" << study.mc.shards
      << " --out DIR writes the study\n";
  return out.str();
}

std::string InterruptionText(const Study& study, const EngineResult& result, const std::string& dir) {
  const RunRange r = ShardRange(study);
  const std::string of = study.mc.shards ? " of shard " + std::to_string(study.mc.shard) + "/" +
                                               std::to_string(study.mc.shards) + " (runs " + std::to_string(r.first) +
                                               ".." + std::to_string(r.end - 1) + ")"
                                         : " of " + std::to_string(study.mc.runs);
  std::string s = "tra montecarlo: interrupted" +
                  (result.signal ? std::string(" by signal ") + std::to_string(result.signal) : std::string()) +
                  ": runs " + std::to_string(r.first) + ".." +
                  (result.runs_done == r.first ? std::string("(none)") : std::to_string(result.runs_done - 1)) + of +
                  " saved in " + dir + "/" + kRunsPartialCsv;
  if (result.dropped) s += " (" + std::to_string(result.dropped) + " finished later runs will be redone)";
  return s + "; continue with: tra montecarlo --resume " + dir + "\n";
}

}  // namespace tra::montecarlo
