#include "sim/cvode/cvode.hpp"

#include "base/format.hpp"
#include "sim/cvode/serial_ops.hpp"

#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <sunnonlinsol/sunnonlinsol_newton.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

namespace tra {

SunContext::SunContext() {
  SUNContext context = nullptr;
  const int flag = SUNContext_Create(nullptr, &context);
  context_.reset(context);
  if (flag != 0 || !context_) throw SolverError("SUNContext_Create failed", 0.0);
}

CvodeIntegrator::CvodeIntegrator(const SunContext& ctx, int dim, int n_roots, Method method, CVRhsFn rhs,
                                 CVRootFn roots)
    : dim_(dim), n_roots_(n_roots), method_(method) {
  if (method != Method::kAdams && method != Method::kBdf) throw SolverError("CVODE runs adams or bdf only", 0.0);
  if (n_roots < 0) throw SolverError("CvodeIntegrator: the number of root functions is negative", 0.0);
  directions_.assign(static_cast<size_t>(n_roots), 0);
  y_.reset(N_VNew_Serial(dim, ctx.get()));
  if (!y_) throw SolverError("N_VNew_Serial failed", 0.0);
  N_VConst(0.0, y_.get());
  // The vector arithmetic compiled with the project, not Debian's unoptimised
  // build of it, with the fused operations (CVODE's linear combinations of the
  // Nordsieck columns in one loop) enabled; CVODE's clones of y_ inherit it
  // (src/sim/cvode/serial_ops.hpp).
  UseCompiledSerialOps(y_.get());
  dky_.reset(N_VClone(y_.get()));
  if (!dky_) throw SolverError("N_VClone failed", 0.0);
  memory_.reset(CVodeCreate(method == Method::kAdams ? CV_ADAMS : CV_BDF, ctx.get()));
  if (!memory_) throw SolverError("CVodeCreate failed", 0.0);
  void* mem = memory_.get();
  Check(CVodeSetErrHandlerFn(mem, &CvodeIntegrator::ErrorHandler, this), "CVodeSetErrHandlerFn");
  Check(CVodeInit(mem, rhs, 0.0, y_.get()), "CVodeInit");
  Check(CVodeSStolerances(mem, 1e-9, 1e-12), "CVodeSStolerances");
  AttachSolvers(ctx);
  Check(CVodeRootInit(mem, n_roots, roots), "CVodeRootInit");
  Check(CVodeSetNoInactiveRootWarn(mem), "CVodeSetNoInactiveRootWarn");
  Check(CVodeSetMaxNumSteps(mem, 1000000), "CVodeSetMaxNumSteps");
}

// Adams: fixed point. BDF: Newton with the dense direct linear solver.
void CvodeIntegrator::AttachSolvers(const SunContext& ctx) {
  if (method_ == Method::kAdams) {
    nonlinear_.reset(SUNNonlinSol_FixedPoint(y_.get(), 0, ctx.get()));
    if (!nonlinear_) throw SolverError("SUNNonlinSol_FixedPoint failed", 0.0);
    Check(CVodeSetNonlinearSolver(memory_.get(), nonlinear_.get()), "CVodeSetNonlinearSolver");
    return;
  }
  nonlinear_.reset(SUNNonlinSol_Newton(y_.get(), ctx.get()));
  if (!nonlinear_) throw SolverError("SUNNonlinSol_Newton failed", 0.0);
  Check(CVodeSetNonlinearSolver(memory_.get(), nonlinear_.get()), "CVodeSetNonlinearSolver");
  matrix_.reset(SUNDenseMatrix(dim_, dim_, ctx.get()));
  if (matrix_) linear_.reset(SUNLinSol_Dense(y_.get(), matrix_.get(), ctx.get()));
  if (!linear_) throw SolverError("SUNLinSol_Dense failed", 0.0);
  Check(CVodeSetLinearSolver(memory_.get(), linear_.get(), matrix_.get()), "CVodeSetLinearSolver");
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
  throw SolverError(what + " at t = " + General(t_, 17), t_);
}

void CvodeIntegrator::SetUserData(void* data) { Check(CVodeSetUserData(memory_.get(), data), "CVodeSetUserData"); }

void CvodeIntegrator::SetTolerances(double rtol, double atol, CVEwtFn weights) {
  if (weights) {
    Check(CVodeWFtolerances(memory_.get(), weights), "CVodeWFtolerances");
  } else {
    Check(CVodeSStolerances(memory_.get(), rtol, atol), "CVodeSStolerances");
  }
}

void CvodeIntegrator::SetRootDirections(const int* directions, int count) {
  if (count != n_roots_)
    throw std::invalid_argument("CvodeIntegrator::SetRootDirections: " + std::to_string(count) +
                                " directions given for " + std::to_string(n_roots_) + " root functions");
  std::copy(directions, directions + count, directions_.begin());
  Check(CVodeSetRootDirection(memory_.get(), directions_.data()), "CVodeSetRootDirection");
}

void CvodeIntegrator::AddSegmentStats(SolverStats& into) {
  long nst = 0, nfe = 0, nge = 0, netf = 0, nfeLS = 0, ncfn = 0;
  Check(CVodeGetNumSteps(memory_.get(), &nst), "CVodeGetNumSteps");
  Check(CVodeGetNumRhsEvals(memory_.get(), &nfe), "CVodeGetNumRhsEvals");
  Check(CVodeGetNumGEvals(memory_.get(), &nge), "CVodeGetNumGEvals");
  Check(CVodeGetNumErrTestFails(memory_.get(), &netf), "CVodeGetNumErrTestFails");
  Check(CVodeGetNumNonlinSolvConvFails(memory_.get(), &ncfn), "CVodeGetNumNonlinSolvConvFails");
  if (linear_) Check(CVodeGetNumLinRhsEvals(memory_.get(), &nfeLS), "CVodeGetNumLinRhsEvals");
  into.steps += nst;
  into.rhs_evals += nfe + nfeLS;
  into.root_evals += nge;
  into.err_test_fails += netf;
  into.nonlin_conv_fails += ncfn;
}

long CvodeIntegrator::SegmentSensitivityInterventions() {
  if (!sens_initialised_) return 0;
  long setups = 0, fails = 0;
  Check(CVodeGetSensNumLinSolvSetups(memory_.get(), &setups), "CVodeGetSensNumLinSolvSetups");
  Check(CVodeGetNumStepSensSolveFails(memory_.get(), &fails), "CVodeGetNumStepSensSolveFails");
  return setups + fails;
}

long CvodeIntegrator::SensitivityInterventions() {
  return sens_interventions_ + (started_ ? SegmentSensitivityInterventions() : 0);
}

void CvodeIntegrator::Restart(double t0, const double* y0) {
  if (started_) {
    sens_interventions_ += SegmentSensitivityInterventions();
    AddSegmentStats(stats_);
    ++stats_.reinits;
  }
  double* y = N_VGetArrayPointer(y_.get());
  std::copy(y0, y0 + dim_, y);
  t_ = t0;
  last_message_.clear();
  Check(CVodeReInit(memory_.get(), t0, y_.get()), "CVodeReInit");
  started_ = true;
}

void CvodeIntegrator::EnableSensitivities(const SunContext& ctx, int count, CVSensRhsFn rhs,
                                          const std::vector<double>& pbar) {
  if (count < 1 || !sens_.empty() || static_cast<int>(pbar.size()) != count)
    throw SolverError("CvodeIntegrator::EnableSensitivities: one call, count >= 1 and one scale per sensitivity", 0.0);
  auto clones = [&](std::vector<SunPtr<N_Vector>>& owned, std::vector<N_Vector>& raw) {
    for (int j = 0; j < count; ++j) {
      owned.emplace_back(N_VClone(y_.get()));
      if (!owned.back()) throw SolverError("N_VClone failed", 0.0);
      N_VConst(0.0, owned.back().get());
      raw.push_back(owned.back().get());
    }
  };
  clones(sens_, sens_raw_);
  clones(sens_dky_, sens_dky_raw_);
  pbar_ = pbar;
  sens_rhs_ = rhs;
  sens_context_ = ctx.get();
}

// At the first Restart: CVODES passes its sensitivities' right-hand side the
// user data set when they are initialised.
void CvodeIntegrator::InitSensitivities() {
  void* mem = memory_.get();
  const int count = static_cast<int>(sens_.size());
  Check(CVodeSensInit(mem, count, CV_STAGGERED, sens_rhs_, sens_raw_.data()), "CVodeSensInit");
  // the sensitivities' corrector of the state's kind: fixed point for Adams, Newton (the same linear solver) for BDF
  sens_nonlinear_.reset(method_ == Method::kAdams ? SUNNonlinSol_FixedPointSens(count, y_.get(), 0, sens_context_)
                                                  : SUNNonlinSol_NewtonSens(count, y_.get(), sens_context_));
  if (!sens_nonlinear_) throw SolverError("the sensitivities' nonlinear solver could not be created", 0.0);
  Check(CVodeSetNonlinearSolverSensStg(mem, sens_nonlinear_.get()), "CVodeSetNonlinearSolverSensStg");
  Check(CVodeSetSensParams(mem, nullptr, pbar_.data(), nullptr), "CVodeSetSensParams");
  Check(CVodeSensEEtolerances(mem), "CVodeSensEEtolerances");
  Check(CVodeSetSensErrCon(mem, SUNFALSE), "CVodeSetSensErrCon");
  Check(CVodeSetSensMaxNonlinIters(mem, 20), "CVodeSetSensMaxNonlinIters");
  sens_initialised_ = true;
}

void CvodeIntegrator::Restart(double t0, const double* y0, const double* s0) {
  Restart(t0, y0);
  for (size_t j = 0; j < sens_.size(); ++j) {
    double* s = N_VGetArrayPointer(sens_[j].get());
    std::copy(s0 + j * static_cast<size_t>(dim_), s0 + (j + 1) * static_cast<size_t>(dim_), s);
  }
  if (!sens_initialised_) {
    InitSensitivities();
  } else {
    Check(CVodeSensReInit(memory_.get(), CV_STAGGERED, sens_raw_.data()), "CVodeSensReInit");
  }
}

void CvodeIntegrator::Sensitivities(double* out) {
  double t = 0;
  Check(CVodeGetSens(memory_.get(), &t, sens_raw_.data()), "CVodeGetSens");
  for (size_t j = 0; j < sens_.size(); ++j) {
    const double* s = N_VGetArrayPointer(sens_[j].get());
    std::copy(s, s + dim_, out + j * static_cast<size_t>(dim_));
  }
}

void CvodeIntegrator::InterpolateSensitivities(double t, double* out) {
  Check(CVodeGetSensDky(memory_.get(), t, 0, sens_dky_raw_.data()), "CVodeGetSensDky");
  for (size_t j = 0; j < sens_dky_.size(); ++j) {
    const double* s = N_VGetArrayPointer(sens_dky_[j].get());
    std::copy(s, s + dim_, out + j * static_cast<size_t>(dim_));
  }
}

void CvodeIntegrator::SetStopTime(double t_stop) { Check(CVodeSetStopTime(memory_.get(), t_stop), "CVodeSetStopTime"); }

IntegratorReturn CvodeIntegrator::Return(int flag, double t_reached) {
  t_ = t_reached;  // before Check, which reports it
  Check(flag, "CVode");
  if (flag == CV_ROOT_RETURN) return IntegratorReturn::kRoot;
  if (flag == CV_TSTOP_RETURN) return IntegratorReturn::kStopTime;
  return IntegratorReturn::kSuccess;
}

IntegratorReturn CvodeIntegrator::Advance(double tout, double& t_reached) {
  const int flag = CVode(memory_.get(), tout, y_.get(), &t_reached, CV_NORMAL);
  return Return(flag, t_reached);
}

IntegratorReturn CvodeIntegrator::Step(double tout, double& t_reached) {
  const int flag = CVode(memory_.get(), tout, y_.get(), &t_reached, CV_ONE_STEP);
  return Return(flag, t_reached);
}

void CvodeIntegrator::Interpolate(double t, double* out) {
  Check(CVodeGetDky(memory_.get(), t, 0, dky_.get()), "CVodeGetDky");
  const double* d = N_VGetArrayPointer(dky_.get());
  std::copy(d, d + dim_, out);
}

void CvodeIntegrator::RootsFound(int* found) { Check(CVodeGetRootInfo(memory_.get(), found), "CVodeGetRootInfo"); }

double* CvodeIntegrator::state() const { return N_VGetArrayPointer(y_.get()); }

SolverStats CvodeIntegrator::Stats() {
  SolverStats total = stats_;
  if (started_) AddSegmentStats(total);
  return total;
}

}  // namespace tra
