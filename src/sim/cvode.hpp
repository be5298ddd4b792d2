// RAII wrapper of the SUNDIALS CVODE integrator (6.4): context, vector,
// solver memory, linear and nonlinear solvers are owned and freed here, and
// every return code goes through one check that names the call.
#pragma once

#include <cvode/cvode.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>
#include <sundials/sundials_nvector.h>

#include <stdexcept>
#include <string>

#include "model/params.hpp"
#include "sim/result.hpp"

namespace tra {

/// A failed integration: for CVODE the call's name, its return code's name and
/// CVODE's message; for dopri5 what its step control gave up on.
class SolverError : public std::runtime_error {
 public:
  SolverError(const std::string& what, double t) : std::runtime_error(what), t_(t) {}
  double t() const { return t_; }

 private:
  double t_;
};

/// Owns a SUNContext.
class SunContext {
 public:
  SunContext();
  ~SunContext();
  SunContext(const SunContext&) = delete;
  SunContext& operator=(const SunContext&) = delete;
  SUNContext get() const { return ctx_; }

 private:
  SUNContext ctx_ = nullptr;
};

/// One CVODE integrator of fixed dimension with root finding.
/// Adams uses the fixed-point nonlinear solver (nonstiff); BDF uses Newton
/// with a dense direct linear solver and a difference-quotient Jacobian.
class CvodeIntegrator {
 public:
  CvodeIntegrator(const SunContext& ctx, int dim, int n_roots, Method method, CVRhsFn rhs, CVRootFn roots);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  int dim() const { return dim_; }
  Method method() const { return method_; }

  /// Sets the data passed to the right-hand side and root functions.
  void SetUserData(void* data);
  /// Scalar tolerances. With `weights` (which must compute the same weights
  /// 1 / (rtol |y_i| + atol) from the user data) CVODE calls it instead of
  /// its generic vector operations for the error weights.
  void SetTolerances(double rtol, double atol, CVEwtFn weights = nullptr);
  void SetRootDirections(const int* directions);
  /// Restarts at (t0, y0), after adding the counters of the previous segment
  /// to the statistics.
  void Restart(double t0, const double* y0);
  void SetStopTime(double t_stop);
  /// Advances toward tout (CV_NORMAL). Returns CV_SUCCESS, CV_TSTOP_RETURN
  /// or CV_ROOT_RETURN; throws SolverError on a failure.
  int Advance(double tout, double& t_reached);
  /// Takes one internal step toward tout (CV_ONE_STEP); returns as Advance.
  int Step(double tout, double& t_reached);
  /// The interpolated state at t within the last step (CVodeGetDky, k = 0).
  void Interpolate(double t, double* out);
  /// Root slots found at the last CV_ROOT_RETURN (nonzero = found).
  void RootsFound(int* found);
  /// The state at the last returned time.
  double* state() const;
  /// Counters since the first Restart of this run, including the current segment.
  SolverStats Stats();
  /// Starts a new run: zeroes the statistics.
  void ResetStats() {
    stats_ = SolverStats{};
    started_ = false;
  }

 private:
  void Check(int flag, const char* call) const;
  void Free();
  void AddSegmentStats(SolverStats& into);
  static void ErrorHandler(int code, const char* module, const char* function, char* msg, void* self);

  int dim_;
  int n_roots_;
  Method method_;
  void* mem_ = nullptr;
  N_Vector y_ = nullptr;
  N_Vector dky_ = nullptr;  // for Interpolate
  SUNMatrix matrix_ = nullptr;
  SUNLinearSolver linear_ = nullptr;
  SUNNonlinearSolver nonlinear_ = nullptr;
  bool started_ = false;
  double t_ = 0;
  SolverStats stats_;
  std::string last_message_;
};

}  // namespace tra
