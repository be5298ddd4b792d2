// RAII wrapper of the SUNDIALS CVODES integrator (6.4): context, vectors,
// solver memory, linear and nonlinear solvers are each held by a
// std::unique_ptr whose deleter is the SUNDIALS free function, so no path
// frees by hand, and every return code goes through one check that names the
// call.
#pragma once

#include <cvodes/cvodes.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>
#include <sundials/sundials_nvector.h>

#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "model/params.hpp"
#include "sim/integrator.hpp"

namespace tra {

/// Frees a SUNDIALS handle with the library's function for its type.
struct SunDeleter {
  void operator()(SUNContext context) const { SUNContext_Free(&context); }
  void operator()(N_Vector vector) const { N_VDestroy(vector); }
  void operator()(SUNMatrix matrix) const { SUNMatDestroy(matrix); }
  void operator()(SUNLinearSolver solver) const { SUNLinSolFree(solver); }
  void operator()(SUNNonlinearSolver solver) const { SUNNonlinSolFree(solver); }
};

/// Owns one SUNDIALS handle (SUNContext, N_Vector, SUNMatrix, SUNLinearSolver
/// or SUNNonlinearSolver; each is a pointer to an opaque struct).
template <class Handle>
using SunPtr = std::unique_ptr<std::remove_pointer_t<Handle>, SunDeleter>;

/// Frees CVODE's solver memory (CVodeFree).
struct CvodeMemoryDeleter {
  void operator()(void* memory) const { CVodeFree(&memory); }
};
using CvodeMemory = std::unique_ptr<void, CvodeMemoryDeleter>;

/// Owns a SUNContext.
class SunContext {
 public:
  /// @throws SolverError if SUNContext_Create fails.
  SunContext();
  SUNContext get() const { return context_.get(); }

 private:
  SunPtr<SUNContext> context_;
};

/// One CVODE integrator of fixed dimension with root finding.
/// Adams uses the fixed-point nonlinear solver (nonstiff); BDF uses Newton
/// with a dense direct linear solver and a difference-quotient Jacobian.
/// Optionally with CVODES's forward sensitivities (EnableSensitivities).
class CvodeIntegrator {
 public:
  /// @throws SolverError if a SUNDIALS object cannot be created or set up,
  ///         or `method` is not adams or bdf, or n_roots < 0.
  CvodeIntegrator(const SunContext& ctx, int dim, int n_roots, Method method, CVRhsFn rhs, CVRootFn roots);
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
  /// Forward sensitivities s_j = dy/dp_j, j < count, whose right-hand side
  /// `rhs` computes (it gets the user data). The staggered corrector, with
  /// the sensitivities left out of the local error test: the steps are those
  /// the state alone takes, so the state is the run's without
  /// sensitivities. The corrector's convergence test weighs s_j as the state
  /// weighs pbar_j s_j (CVodeSensEEtolerances), pbar_j the size of p_j.
  /// Call once, after SetUserData and before the first Restart, which
  /// initialises them; every Restart then takes s(t0).
  /// @throws SolverError if CVODES refuses, or count < 1.
  void EnableSensitivities(const SunContext& ctx, int count, CVSensRhsFn rhs, const std::vector<double>& pbar);
  /// Since ResetStats: the times the sensitivities' corrector set the shared
  /// linear solver up, plus the steps their corrector failed. Zero means the
  /// state took the steps it takes without sensitivities.
  long SensitivityInterventions();
  /// The direction in which each root function counts (+1 rising, -1
  /// falling, 0 both), one per root function.
  /// @throws std::invalid_argument unless count is the number of root functions.
  void SetRootDirections(const int* directions, int count);
  /// Restarts at (t0, y0), after adding the counters of the previous segment
  /// to the statistics.
  void Restart(double t0, const double* y0);
  /// The same with the sensitivities s_j(t0) = s0[j * dim() + i].
  void Restart(double t0, const double* y0, const double* s0);
  void SetStopTime(double t_stop);
  /// Advances toward tout (CV_NORMAL). Returns kSuccess at tout, kStopTime or
  /// kRoot; throws SolverError on a failure.
  IntegratorReturn Advance(double tout, double& t_reached);
  /// Takes one internal step toward tout (CV_ONE_STEP); returns as Advance.
  IntegratorReturn Step(double tout, double& t_reached);
  /// The interpolated state at t within the last step (CVodeGetDky, k = 0).
  void Interpolate(double t, double* out);
  /// The sensitivities at t within the last step, out[j * dim() + i] (CVodeGetSensDky, k = 0).
  void InterpolateSensitivities(double t, double* out);
  /// The sensitivities at the last returned time, out[j * dim() + i] (CVodeGetSens).
  void Sensitivities(double* out);
  /// Root slots found at the last kRoot return (nonzero = found).
  void RootsFound(int* found);
  /// The state at the last returned time.
  double* state() const;
  /// Counters since the first Restart of this run, including the current segment.
  SolverStats Stats();
  /// Starts a new run: zeroes the statistics.
  void ResetStats() {
    stats_ = SolverStats{};
    sens_interventions_ = 0;
    started_ = false;
  }

 private:
  void Check(int flag, const char* call) const;
  IntegratorReturn Return(int flag, double t_reached);
  void AttachSolvers(const SunContext& ctx);
  void InitSensitivities();
  void AddSegmentStats(SolverStats& into);
  long SegmentSensitivityInterventions();
  static void ErrorHandler(int code, const char* module, const char* function, char* msg, void* self);

  int dim_;
  int n_roots_;
  Method method_;
  // Declared in the reverse order of freeing: CVODE's memory goes first, as
  // it refers to the solvers and the vectors.
  SunPtr<N_Vector> y_;
  SunPtr<N_Vector> dky_;  // for Interpolate
  SunPtr<SUNMatrix> matrix_;
  SunPtr<SUNLinearSolver> linear_;
  SunPtr<SUNNonlinearSolver> nonlinear_;
  std::vector<SunPtr<N_Vector>> sens_;  // the sensitivities' vectors (EnableSensitivities)
  std::vector<N_Vector> sens_raw_;      // the same, as CVODES takes them
  std::vector<SunPtr<N_Vector>> sens_dky_;
  std::vector<N_Vector> sens_dky_raw_;
  std::vector<double> pbar_;  // CVodeSetSensParams keeps the pointer
  SunPtr<SUNNonlinearSolver> sens_nonlinear_;
  CVSensRhsFn sens_rhs_ = nullptr;
  SUNContext sens_context_ = nullptr;
  bool sens_initialised_ = false;
  CvodeMemory memory_;
  std::vector<int> directions_;  // CVodeSetRootDirection's copy, one per root function
  bool started_ = false;
  double t_ = 0;
  SolverStats stats_;
  long sens_interventions_ = 0;  // of the segments before the current one
  std::string last_message_;
};

}  // namespace tra
