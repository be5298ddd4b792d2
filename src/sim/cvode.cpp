#include "sim/cvode.hpp"

#include "sim/serial_ops.hpp"

#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <sunnonlinsol/sunnonlinsol_newton.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>

namespace tra {

namespace {
std::string Where(double t) {
  std::ostringstream os;
  os.precision(17);
  os << " at t = " << t;
  return os.str();
}
}  // namespace

SunContext::SunContext() {
  if (SUNContext_Create(nullptr, &ctx_) != 0 || !ctx_) throw SolverError("SUNContext_Create failed", 0.0);
}
SunContext::~SunContext() { SUNContext_Free(&ctx_); }

CvodeIntegrator::CvodeIntegrator(const SunContext& ctx, int dim, int n_roots, Method method, CVRhsFn rhs,
                                 CVRootFn roots)
    : dim_(dim), n_roots_(n_roots), method_(method) {
  if (method != Method::kAdams && method != Method::kBdf) throw SolverError("CVODE runs adams or bdf only", 0.0);
  y_ = N_VNew_Serial(dim, ctx.get());
  if (!y_) throw SolverError("N_VNew_Serial failed", 0.0);
  N_VConst(0.0, y_);
  // The vector arithmetic compiled with the project, not Debian's unoptimised
  // build of it, with the fused operations (CVODE's linear combinations of the
  // Nordsieck columns in one loop) enabled; CVODE's clones of y_ inherit it
  // (src/sim/serial_ops.hpp).
  UseCompiledSerialOps(y_);
  dky_ = N_VClone(y_);
  if (!dky_) {
    N_VDestroy(y_);
    throw SolverError("N_VClone failed", 0.0);
  }
  mem_ = CVodeCreate(method == Method::kAdams ? CV_ADAMS : CV_BDF, ctx.get());
  if (!mem_) {
    N_VDestroy(dky_);
    N_VDestroy(y_);
    throw SolverError("CVodeCreate failed", 0.0);
  }
  try {
    Check(CVodeSetErrHandlerFn(mem_, &CvodeIntegrator::ErrorHandler, this), "CVodeSetErrHandlerFn");
    Check(CVodeInit(mem_, rhs, 0.0, y_), "CVodeInit");
    Check(CVodeSStolerances(mem_, 1e-9, 1e-12), "CVodeSStolerances");
    if (method == Method::kAdams) {
      nonlinear_ = SUNNonlinSol_FixedPoint(y_, 0, ctx.get());
      if (!nonlinear_) throw SolverError("SUNNonlinSol_FixedPoint failed", 0.0);
      Check(CVodeSetNonlinearSolver(mem_, nonlinear_), "CVodeSetNonlinearSolver");
    } else {
      nonlinear_ = SUNNonlinSol_Newton(y_, ctx.get());
      if (!nonlinear_) throw SolverError("SUNNonlinSol_Newton failed", 0.0);
      Check(CVodeSetNonlinearSolver(mem_, nonlinear_), "CVodeSetNonlinearSolver");
      matrix_ = SUNDenseMatrix(dim, dim, ctx.get());
      linear_ = matrix_ ? SUNLinSol_Dense(y_, matrix_, ctx.get()) : nullptr;
      if (!linear_) throw SolverError("SUNLinSol_Dense failed", 0.0);
      Check(CVodeSetLinearSolver(mem_, linear_, matrix_), "CVodeSetLinearSolver");
    }
    Check(CVodeRootInit(mem_, n_roots, roots), "CVodeRootInit");
    Check(CVodeSetNoInactiveRootWarn(mem_), "CVodeSetNoInactiveRootWarn");
    Check(CVodeSetMaxNumSteps(mem_, 1000000), "CVodeSetMaxNumSteps");
  } catch (...) {
    Free();
    throw;
  }
}

CvodeIntegrator::~CvodeIntegrator() { Free(); }

void CvodeIntegrator::Free() {
  if (mem_) CVodeFree(&mem_);
  if (nonlinear_) SUNNonlinSolFree(nonlinear_);
  if (linear_) SUNLinSolFree(linear_);
  if (matrix_) SUNMatDestroy(matrix_);
  if (dky_) N_VDestroy(dky_);
  if (y_) N_VDestroy(y_);
  mem_ = nullptr;
  nonlinear_ = nullptr;
  linear_ = nullptr;
  matrix_ = nullptr;
  y_ = nullptr;
  dky_ = nullptr;
}

void CvodeIntegrator::ErrorHandler(int, const char*, const char* function, char* msg, void* self) {
  auto* me = static_cast<CvodeIntegrator*>(self);
  me->last_message_ = std::string(function ? function : "CVODE") + ": " + (msg ? msg : "");
}

void CvodeIntegrator::Check(int flag, const char* call) const {
  if (flag >= 0) return;
  // CVodeGetReturnFlagName returns a string the caller owns and must free.
  char* name = CVodeGetReturnFlagName(flag);
  std::string what = std::string(call) + " failed with " + (name ? name : "an unknown flag");
  std::free(name);
  if (!last_message_.empty()) what += " (" + last_message_ + ")";
  throw SolverError(what + Where(t_), t_);
}

void CvodeIntegrator::SetUserData(void* data) { Check(CVodeSetUserData(mem_, data), "CVodeSetUserData"); }

void CvodeIntegrator::SetTolerances(double rtol, double atol, CVEwtFn weights) {
  if (weights) {
    Check(CVodeWFtolerances(mem_, weights), "CVodeWFtolerances");
  } else {
    Check(CVodeSStolerances(mem_, rtol, atol), "CVodeSStolerances");
  }
}

void CvodeIntegrator::SetRootDirections(const int* directions) {
  int d[16];
  std::copy(directions, directions + n_roots_, d);
  Check(CVodeSetRootDirection(mem_, d), "CVodeSetRootDirection");
}

void CvodeIntegrator::AddSegmentStats(SolverStats& into) {
  long nst = 0, nfe = 0, nge = 0, netf = 0, nfeLS = 0, ncfn = 0;
  Check(CVodeGetNumSteps(mem_, &nst), "CVodeGetNumSteps");
  Check(CVodeGetNumRhsEvals(mem_, &nfe), "CVodeGetNumRhsEvals");
  Check(CVodeGetNumGEvals(mem_, &nge), "CVodeGetNumGEvals");
  Check(CVodeGetNumErrTestFails(mem_, &netf), "CVodeGetNumErrTestFails");
  Check(CVodeGetNumNonlinSolvConvFails(mem_, &ncfn), "CVodeGetNumNonlinSolvConvFails");
  if (linear_) Check(CVodeGetNumLinRhsEvals(mem_, &nfeLS), "CVodeGetNumLinRhsEvals");
  into.steps += nst;
  into.rhs_evals += nfe + nfeLS;
  into.root_evals += nge;
  into.err_test_fails += netf;
  into.nonlin_conv_fails += ncfn;
}

void CvodeIntegrator::Restart(double t0, const double* y0) {
  if (started_) {
    AddSegmentStats(stats_);
    ++stats_.reinits;
  }
  double* y = N_VGetArrayPointer(y_);
  std::copy(y0, y0 + dim_, y);
  t_ = t0;
  last_message_.clear();
  Check(CVodeReInit(mem_, t0, y_), "CVodeReInit");
  started_ = true;
}

void CvodeIntegrator::SetStopTime(double t_stop) { Check(CVodeSetStopTime(mem_, t_stop), "CVodeSetStopTime"); }

int CvodeIntegrator::Advance(double tout, double& t_reached) {
  const int flag = CVode(mem_, tout, y_, &t_reached, CV_NORMAL);
  t_ = t_reached;
  Check(flag, "CVode");
  return flag;
}

int CvodeIntegrator::Step(double tout, double& t_reached) {
  const int flag = CVode(mem_, tout, y_, &t_reached, CV_ONE_STEP);
  t_ = t_reached;
  Check(flag, "CVode");
  return flag;
}

void CvodeIntegrator::Interpolate(double t, double* out) {
  Check(CVodeGetDky(mem_, t, 0, dky_), "CVodeGetDky");
  const double* d = N_VGetArrayPointer(dky_);
  std::copy(d, d + dim_, out);
}

void CvodeIntegrator::RootsFound(int* found) { Check(CVodeGetRootInfo(mem_, found), "CVodeGetRootInfo"); }

double* CvodeIntegrator::state() const { return N_VGetArrayPointer(y_); }

SolverStats CvodeIntegrator::Stats() {
  SolverStats total = stats_;
  if (started_) AddSegmentStats(total);
  return total;
}

}  // namespace tra
