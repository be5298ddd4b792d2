#include "sim/result.hpp"

namespace tra {

const char* StatusName(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kSolverFailure: return "solver_failure";
    case Status::kNonFinite: return "non_finite";
  }
  return "?";
}

}  // namespace tra
