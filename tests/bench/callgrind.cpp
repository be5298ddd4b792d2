#include "bench/callgrind.hpp"

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace tra::bench {

namespace {

bool StartsWith(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

// "(id) name" defines id; "(id)" refers to it; a plain name is itself.
std::string Resolve(const std::string& spec, std::map<std::string, std::string>& table) {
  if (spec.empty() || spec[0] != '(') return spec;
  const size_t close = spec.find(')');
  if (close == std::string::npos) return spec;
  const std::string id = spec.substr(0, close + 1);
  if (close + 1 < spec.size()) {
    std::string name = spec.substr(close + 1);
    const size_t start = name.find_first_not_of(' ');
    name = start == std::string::npos ? "" : name.substr(start);
    table[id] = name;
    return name;
  }
  const auto it = table.find(id);
  return it == table.end() ? id : it->second;
}

// The first event (Ir) of a cost line "position cost ...".
long long CostOf(const std::string& line) {
  size_t i = 0;
  while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;  // position
  while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
  if (i >= line.size()) return 0;
  return std::strtoll(line.c_str() + i, nullptr, 10);
}

}  // namespace

CallgrindProfile ReadCallgrind(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  CallgrindProfile prof;
  std::map<std::string, std::string> fn_names, ob_names;
  std::string object, cob, callee_object, fn, callee;
  bool have_cob = false;
  bool pending_call = false;
  long long pending_count = 0;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const char c = line[0];
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '*') {
      const long long cost = CostOf(line);
      if (pending_call) {
        pending_call = false;
        auto& f = prof.functions[fn];
        f.inclusive += cost;
        auto& e = prof.edges[fn][callee];
        e.first += pending_count;
        e.second += cost;
        auto& g = prof.functions[callee];
        if (g.name.empty()) {
          g.name = callee;
          g.object = callee_object;
        }
        g.calls_in += pending_count;
      } else {
        auto& f = prof.functions[fn];
        f.self += cost;
        f.inclusive += cost;
      }
      continue;
    }
    if (StartsWith(line, "ob=")) {
      object = Resolve(line.substr(3), ob_names);
    } else if (StartsWith(line, "cob=")) {
      cob = Resolve(line.substr(4), ob_names);
      have_cob = true;
    } else if (StartsWith(line, "fn=")) {
      fn = Resolve(line.substr(3), fn_names);
      auto& f = prof.functions[fn];
      if (f.name.empty()) f.name = fn;
      if (f.object.empty()) f.object = object;
    } else if (StartsWith(line, "cfn=")) {
      callee = Resolve(line.substr(4), fn_names);
      callee_object = have_cob ? cob : object;  // cob= applies to this call only
      have_cob = false;
    } else if (StartsWith(line, "calls=")) {
      pending_call = true;
      pending_count = std::strtoll(line.c_str() + 6, nullptr, 10);
    } else if (StartsWith(line, "summary:") || StartsWith(line, "totals:")) {
      const size_t colon = line.find(':');
      prof.total = std::strtoll(line.c_str() + colon + 1, nullptr, 10);
    }
    // fl=, fi=, fe=, cfi=, cfl= and the header lines only change positions or describe the run.
  }
  if (prof.functions.empty()) throw std::runtime_error(path + ": no callgrind data");
  return prof;
}

long long CallgrindProfile::InclusiveOf(const std::vector<std::string>& prefixes) const {
  long long sum = 0;
  for (const auto& [name, f] : functions)
    for (const std::string& p : prefixes)
      if (StartsWith(name, p)) {
        sum += f.inclusive;
        break;
      }
  return sum;
}

namespace {
bool AnyPrefix(const std::string& s, const std::vector<std::string>& prefixes) {
  for (const std::string& p : prefixes)
    if (StartsWith(s, p)) return true;
  return false;
}
}  // namespace

long long CallgrindProfile::CallsFrom(const std::vector<std::string>& callers,
                                      const std::vector<std::string>& callees) const {
  long long sum = 0;
  for (const auto& [caller, targets] : edges) {
    if (!AnyPrefix(caller, callers)) continue;
    for (const auto& [callee, e] : targets)
      if (AnyPrefix(callee, callees)) sum += e.second;
  }
  return sum;
}

}  // namespace tra::bench
