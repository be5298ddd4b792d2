// Reading a callgrind output file (valgrind --tool=callgrind): the self
// and inclusive instruction counts (Ir) of every function, and the call
// edges, so that the report can say where the instructions of a simulation
// go. Format: valgrind's "Callgrind Format Specification" (name
// compression, `calls=` lines followed by the call's inclusive cost).
#pragma once

#include <map>
#include <string>
#include <vector>

namespace tra::bench {

struct CallgrindProfile {
  struct Function {
    std::string name;
    std::string object;  ///< the shared object or executable
    long long self = 0;
    long long inclusive = 0;  ///< self + the inclusive costs of its calls
    long long calls_in = 0;   ///< how many times it was called
  };
  long long total = 0;  ///< summary / totals line
  std::map<std::string, Function> functions;  ///< by name
  /// caller -> callee -> (calls, inclusive cost of those calls)
  std::map<std::string, std::map<std::string, std::pair<long long, long long>>> edges;

  /// Sum of the inclusive costs of the functions whose name starts with any of `prefixes`.
  long long InclusiveOf(const std::vector<std::string>& prefixes) const;
  /// Inclusive cost of the calls made by functions whose name starts with one
  /// of `callers` to functions whose name starts with one of `callees`.
  long long CallsFrom(const std::vector<std::string>& callers, const std::vector<std::string>& callees) const;
};

/// @throws std::runtime_error if the file cannot be read or parsed.
CallgrindProfile ReadCallgrind(const std::string& path);

}  // namespace tra::bench
