// `tra montecarlo --merge DIR_1 ... DIR_N --out DIR`: the shards of a study
// (mc.shard = K/N, each run as its own process) joined into the study's
// folder, as if it had run in one process: runs.csv the concatenation of the
// shards' rows, the statistics read from it as --resume reads a partial
// runs.csv, the phi(t) envelope from the shards' envelope states.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "montecarlo/study.hpp"
#include "montecarlo/summary.hpp"

namespace tra::montecarlo {

/// One checked shard folder.
struct Shard {
  std::string dir;
  nlohmann::ordered_json json;  ///< its shard.json
};

/// The study file of a merge: DIR_1/study.ini of the first folder given,
/// once that folder is a shard folder (shard.json, study.ini).
/// @throws UsageError naming the folder and the rule.
std::string ShardStudyFile(const std::vector<std::string>& dirs);

/// The shard folders `dirs` checked against `study` (that of the first) and
/// against --out `out`, in the order of K, every one read-locked. Refused,
/// naming the folder and the rule, before anything is written: a folder that
/// is not a shard, --out equal to a shard folder, a shard of another study
/// (study hash), of another design (mc.runs, mc.seed, mc.sampling,
/// mc.sensitivity) or other settings (study.ini), of another N, an unfinished
/// shard, two shards of one range (overlapping), missing shards (named by K),
/// a run range or runs.csv that is not the one shard.json records, and an
/// --out that holds an interrupted study.
/// @throws UsageError.
std::vector<Shard> CheckShards(const Study& study, const std::vector<std::string>& dirs, const std::string& out);

/// Writes the study of the checked `shards` into `out`: runs.csv, summary.json
/// (its performance the shards' summed; the cross-check run here on
/// `threads` threads), envelope.csv and study.ini, as one set. Returns the summary.
/// @throws UsageError if a shard's rows do not fit the study, std::runtime_error for I/O failures.
StudySummary MergeShards(const Study& study, const std::vector<Shard>& shards, const std::string& out, int threads);

}  // namespace tra::montecarlo
