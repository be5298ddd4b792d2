// What the two integrators of the simulator (CVODE in src/sim/cvode, the
// explicit Dormand-Prince 5(4) of src/sim/dopri5) have in common: the error
// they throw, what a call to Advance or Step returns, and their counters.
#pragma once

#include <stdexcept>
#include <string>

namespace tra {

/// A failed integration: for CVODE the call's name, its return code's name and
/// CVODE's message; for dopri5 what its step control gave up on.
class SolverError : public std::runtime_error {
 public:
  SolverError(const std::string& what, double t) : std::runtime_error(what), t_(t) {}
  /// The time [s] the integrator had reached when it failed.
  double t() const { return t_; }

 private:
  double t_;
};

/// Where a call to Advance or Step ended (CVODE's CV_SUCCESS,
/// CV_TSTOP_RETURN and CV_ROOT_RETURN).
enum class IntegratorReturn {
  kSuccess,   ///< Advance: tout reached; Step: one step taken
  kStopTime,  ///< the stop time was reached exactly
  kRoot,      ///< a root function crossed zero: RootsFound says which, restart before going on
};

/// Counters of the integrator, summed over all restarts.
struct SolverStats {
  long steps = 0;
  long rhs_evals = 0;       ///< including those for difference-quotient Jacobians
  long root_evals = 0;
  long reinits = 0;
  long err_test_fails = 0;
  long nonlin_conv_fails = 0;
};

}  // namespace tra
