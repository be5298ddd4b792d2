#include "fit/problem.hpp"

#include "base/number.hpp"
#include "model/options.hpp"

namespace tra::fit {

size_t Problem::residual_count() const {
  return (data ? static_cast<size_t>(data->values()) : 0) + targets.size();
}

bool Problem::absolute_sigma() const {
  for (bool given : column_sigma_given)
    if (!given) return false;
  for (const Target& t : targets)
    if (!t.sigma_given) return false;
  return true;
}

std::vector<Assignment> Problem::Combinations() const {
  std::vector<Assignment> out = {{}};
  for (const Enumerated& e : enumerated) {
    std::vector<Assignment> next;
    for (const Assignment& a : out) {
      for (const std::string& v : e.values) {
        Assignment b = a;
        b.emplace_back(e.option, v);
        next.push_back(std::move(b));
      }
    }
    out = std::move(next);
  }
  return out;
}

Params Problem::RunParams(size_t run, const Assignment& assignment, const std::vector<double>& x) const {
  Params p = runs[run].base;
  for (const auto& [option, value] : assignment) SetOption(p, option, value);
  for (size_t j = 0; j < parameters.size(); ++j)
    for (const std::string& option : parameters[j].options) SetOption(p, option, FormatDouble(x[j]));
  p.Validate();
  return p;
}

std::vector<double> Problem::Start() const {
  std::vector<double> x;
  for (const Parameter& p : parameters) x.push_back(p.start);
  return x;
}

std::string AssignmentText(const Assignment& assignment) {
  if (assignment.empty()) return "(none)";
  std::string s;
  for (const auto& [option, value] : assignment) s += (s.empty() ? "" : ", ") + option + "=" + value;
  return s;
}

}  // namespace tra::fit
