// The recorded sensor noise of sensor.noise_file (docs/model.md section 3): CSV
// rows `k,n_phi,n_rate` in radians, one per sample, row k used at sample k.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "model/noise.hpp"
#include "model/params.hpp"

namespace tra {

/// The longest line a noise file may have (a row takes about 60 characters).
constexpr std::size_t kMaxNoiseLine = 4096;

/// Reads a noise file: CSV rows `k,n_phi,n_rate` (radians, decimal numbers of
/// magnitude at most 10 rad), an optional header line that is exactly
/// `k,n_phi,n_rate`, k = 0, 1, 2, ... in order; at least `min_rows`
/// rows; a regular file (not a folder or a device), lines of at most
/// kMaxNoiseLine characters, no NUL bytes.
/// @throws std::invalid_argument naming the file, the line and the rule.
std::vector<NoiseSample> ReadNoiseFile(const std::string& path, long min_rows);

/// The noise a run of `params` replays: sensor.noise_file read with one row
/// per sample k = 0..N, or nullopt when the run names no file (or runs the
/// continuous controller, which takes no noise).
/// @throws std::invalid_argument as ReadNoiseFile.
std::optional<std::vector<NoiseSample>> ReadRunNoise(const Params& params);

/// Writes samples in the format ReadNoiseFile reads, 17 significant digits.
/// @throws std::runtime_error if the file cannot be written.
void WriteNoiseFile(const std::string& path, const std::vector<NoiseSample>& noise);

}  // namespace tra
