// The checkpoint of an interrupted optimisation (DIR/checkpoint.json): the
// study it belongs to and every simulated evaluation, the gains as their
// exact bits with their samples. `tra optimize ... --resume` runs the same
// deterministic optimiser again and answers the evaluations it finds here,
// so the resumed result is the uninterrupted one.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "optimize/driver.hpp"
#include "optimize/objective.hpp"
#include "optimize/setup.hpp"

namespace tra::optimize {

inline constexpr const char* kCheckpointJson = "checkpoint.json";

/// What makes two optimisations the same: the resolved set-up (optimize.ini
/// without optimize.threads, which changes nothing) and every scenario as resolved.
std::string StudyFingerprint(const Study& study);

/// Writes DIR/checkpoint.json atomically: the fingerprint and every evaluation
/// of `history` that was simulated (not cached), the start included.
/// @throws std::runtime_error if it cannot be written.
void WriteCheckpoint(const std::string& dir, const std::string& fingerprint, const std::vector<Evaluation>& history);

/// The evaluations of DIR/checkpoint.json.
/// @throws UsageError if it is missing or unreadable, or was written for
///         another study (not `fingerprint`).
Answers ReadCheckpoint(const std::string& dir, const std::string& fingerprint);

/// tra pareto's checkpoint: per controller (its name), every simulated evaluation of its front so far.
void WriteParetoCheckpoint(const std::string& dir, const std::string& fingerprint,
                           const std::vector<std::pair<std::string, const std::vector<Evaluation>*>>& fronts);

/// The answers per controller of DIR/checkpoint.json written by tra pareto.
/// @throws UsageError as ReadCheckpoint (and for a checkpoint of tra optimize).
std::map<std::string, Answers> ReadParetoCheckpoint(const std::string& dir, const std::string& fingerprint);

}  // namespace tra::optimize
