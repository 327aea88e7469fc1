#include "plants/rotation_ode.hpp"

#include <cvode/cvode.h>
#include <fmt/format.h>
#include <nvector/nvector_serial.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "framework/loop/plant.hpp"

namespace poltrack {

RotationOde::RotationOde(RateSource& source, const Stokes& s0, double max_step, const OdeTolerances& tol)
    : source_(source), restart_drift_(std::max(1e-6, 10.0 * tol.rtol)) {
  auto check = [this](const char* what, int flag) {
    if (flag < 0) fail(what, flag);
  };
  try {
    check("SUNContext_Create", SUNContext_Create(nullptr, &sunctx_));
    y_ = N_VNew_Serial(3, sunctx_);
    dky_ = N_VNew_Serial(3, sunctx_);
    if (!y_ || !dky_) fail("N_VNew_Serial", -1);
    double* y = N_VGetArrayPointer(y_);
    y[0] = s0.x(), y[1] = s0.y(), y[2] = s0.z();
    cvode_ = CVodeCreate(CV_ADAMS, sunctx_);
    if (!cvode_) fail("CVodeCreate", -1);
    check("CVodeSetErrHandlerFn", CVodeSetErrHandlerFn(cvode_, &RotationOde::on_error, this));
    check("CVodeInit", CVodeInit(cvode_, &RotationOde::rhs, 0.0, y_));
    check("CVodeSStolerances", CVodeSStolerances(cvode_, tol.rtol, tol.atol));
    check("CVodeSetUserData", CVodeSetUserData(cvode_, this));
    nls_ = SUNNonlinSol_FixedPoint(y_, 0, sunctx_);
    if (!nls_) fail("SUNNonlinSol_FixedPoint", -1);
    check("CVodeSetNonlinearSolver", CVodeSetNonlinearSolver(cvode_, nls_));
    check("CVodeSetMaxStep", CVodeSetMaxStep(cvode_, max_step));
    // Omega is C4 (plants/ou_spline.hpp), so orders beyond about 6 gain nothing and
    // fail more error tests: 6 took 10 % less time per period than the default 12.
    check("CVodeSetMaxOrd", CVodeSetMaxOrd(cvode_, 6));
    // An explicit first step: CVODE's own estimate would probe Omega far ahead of
    // the rate source's window.
    check("CVodeSetInitStep", CVodeSetInitStep(cvode_, std::min(max_step, 1e-9)));
  } catch (...) {
    release();
    throw;
  }
}

RotationOde::~RotationOde() { release(); }

void RotationOde::release() {
  if (cvode_) CVodeFree(&cvode_);
  if (nls_) SUNNonlinSolFree(nls_);
  if (dky_) N_VDestroy(dky_);
  if (y_) N_VDestroy(y_);
  if (sunctx_) SUNContext_Free(&sunctx_);
  cvode_ = nullptr, nls_ = nullptr, dky_ = nullptr, y_ = nullptr, sunctx_ = nullptr;
}

int RotationOde::rhs(double t, N_Vector y, N_Vector ydot, void* self) {
  Eigen::Vector3d omega;
  if (!static_cast<RotationOde*>(self)->source_.rate(t, omega)) return -1;  // unrecoverable
  const double* s = N_VGetArrayPointer(y);
  double* d = N_VGetArrayPointer(ydot);
  d[0] = omega[1] * s[2] - omega[2] * s[1];
  d[1] = omega[2] * s[0] - omega[0] * s[2];
  d[2] = omega[0] * s[1] - omega[1] * s[0];
  return 0;
}

void RotationOde::on_error(int, const char*, const char* function, char* msg, void* self) {
  auto* ode = static_cast<RotationOde*>(self);
  std::snprintf(ode->message_, sizeof ode->message_, "%s: %s", function ? function : "CVODE", msg ? msg : "");
}

void RotationOde::fail(const char* what, int flag) const {
  throw PlantError(
      fmt::format("the ODE integrator failed in {} (flag {}){}{}", what, flag, message_[0] ? ": " : "", message_));
}

Stokes RotationOde::at(double t) {
  // Step until CVODE's internal time passes t: the dense output is valid over the
  // last step, [t_ - h_last, t_], which then contains t.
  while (t_ < t) {
    // The tolerances bound each step's error, not the norm, which drifts. The
    // direction of s does not depend on |s| (the ODE is linear), so only now and
    // then is the state put back on the sphere and CVODE restarted there (a
    // restart begins again at order one, with short steps).
    const double* y = N_VGetArrayPointer(y_);
    const double norm = std::sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]);
    if (std::abs(norm - 1.0) > restart_drift_) restart(norm);
    double reached = t_;
    const int flag = CVode(cvode_, t + 1.0, y_, &reached, CV_ONE_STEP);
    if (flag < 0) fail("CVode", flag);
    t_ = reached;
  }
  const int flag = CVodeGetDky(cvode_, t, 0, dky_);
  if (flag < 0) fail("CVodeGetDky", flag);
  const double* d = N_VGetArrayPointer(dky_);
  const Stokes s(d[0], d[1], d[2]);
  const double norm = s.norm();
  norm_drift_ = std::max(norm_drift_, std::abs(norm - 1.0));
  if (!(norm > 0.5 && norm < 2.0)) fail("the state's norm", -1);
  return s / norm;
}

void RotationOde::restart(double norm) {
  // ReInit zeroes CVODE's counters: keep what they counted.
  banked_ = counts();
  N_VScale(1.0 / norm, y_, y_);
  const int flag = CVodeReInit(cvode_, t_, y_);
  if (flag < 0) fail("CVodeReInit", flag);
  ++banked_.restarts;
}

OdeCounts RotationOde::counts() const {
  OdeCounts c = banked_;
  long v = 0;
  if (CVodeGetNumSteps(cvode_, &v) >= 0) c.steps += v;
  if (CVodeGetNumErrTestFails(cvode_, &v) >= 0) c.rejected += v;
  if (CVodeGetNumRhsEvals(cvode_, &v) >= 0) c.rhs += v;
  return c;
}

}  // namespace poltrack
