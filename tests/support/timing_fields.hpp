// The JSON outputs of the optimisation commands without the fields that
// depend on the machine, the threads, the ranks or an interruption (wall
// times, rates, threads, ranks), for comparing two runs of the same study.
#pragma once

#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

namespace tra::testing {

/// Drops, at every depth, the fields that depend on the machine, the threads and the ranks.
inline void DropTiming(nlohmann::ordered_json& j) {
  if (j.is_array())
    for (auto& x : j) DropTiming(x);
  if (!j.is_object()) return;
  for (const char* key : {"threads", "ranks", "wall_time_s", "validation_wall_time_s", "evaluation_time_s",
                          "evaluations_per_second", "simulations_per_second"})
    j.erase(key);
  for (auto& item : j.items()) DropTiming(item.value());
}

/// The JSON file at `path`, its timing fields dropped, as indented text.
inline std::string JsonWithoutTiming(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(text.str());
  DropTiming(j);
  return j.dump(1);
}

}  // namespace tra::testing
