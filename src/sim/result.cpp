#include "sim/result.hpp"

#include <stdexcept>

namespace tra {

const char* StatusName(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kSolverFailure: return "solver_failure";
    case Status::kNonFinite: return "non_finite";
    case Status::kInvalidParameters: return "invalid_parameters";
    case Status::kNonFiniteMetric: return "non_finite_metric";
    case Status::kOutOfBounds: return "out_of_bounds";
    case Status::kError: return "error";
    case Status::kNotRun: return "not_run";
  }
  return "?";
}

Status ParseStatus(const std::string& name) {
  for (Status s : {Status::kOk, Status::kSolverFailure, Status::kNonFinite, Status::kInvalidParameters,
                   Status::kNonFiniteMetric, Status::kOutOfBounds, Status::kError, Status::kNotRun})
    if (name == StatusName(s)) return s;
  throw std::invalid_argument("unknown run status '" + name + "'");
}

}  // namespace tra
