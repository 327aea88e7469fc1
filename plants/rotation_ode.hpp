// ds/dt = Omega(t) x s integrated with SUNDIALS CVODE (Adams, non-stiff, fixed-point
// iteration), one SUNContext per instance (per trial). CVODE takes its own steps,
// one internal step per call, over the whole trial; the state at each control
// instant comes from its dense output (CVodeGetDky) — never a restart per period,
// which would cost more than ten times as much. The tolerances bound each step's
// error, not the norm, which drifts slowly: once it is off by more than
// max(1e-6, 10 rtol) the state is put back on the sphere and CVODE restarted there
// (every few thousand periods), and what at() returns is renormalized too.
#pragma once

#include <sundials/sundials_context.h>
#include <sundials/sundials_nonlinearsolver.h>
#include <sundials/sundials_nvector.h>

#include "framework/core/stokes.hpp"

namespace poltrack {

// Where the rotation rate comes from: Omega(t) in rad/s, or false if t is outside
// what the source can give (CVODE then stops with an error).
class RateSource {
 public:
  virtual ~RateSource() = default;
  virtual bool rate(double t, Eigen::Vector3d& out) = 0;
};

struct OdeTolerances {
  double rtol = 1e-6;  // relative, per step
  double atol = 1e-9;  // absolute, per component of the unit vector s
};

struct OdeCounts {
  long steps = 0;     // internal steps taken
  long rejected = 0;  // steps that failed the error test and were retried
  long rhs = 0;       // evaluations of Omega x s
  long restarts = 0;  // times the state was put back on the sphere and CVODE restarted
};

class RotationOde {
 public:
  // From s(0) = s0; no CVODE step longer than max_step (s).
  RotationOde(RateSource& source, const Stokes& s0, double max_step, const OdeTolerances& tol);
  ~RotationOde();
  RotationOde(const RotationOde&) = delete;
  RotationOde& operator=(const RotationOde&) = delete;

  // s(t), unit, for t >= the previous t asked (PlantError if CVODE fails).
  Stokes at(double t);
  OdeCounts counts() const;
  // The largest | |s| - 1 | of the integrated state at the instants asked so far.
  double norm_drift() const { return norm_drift_; }

 private:
  static int rhs(double t, N_Vector y, N_Vector ydot, void* self);
  static void on_error(int code, const char* module, const char* function, char* msg, void* self);
  [[noreturn]] void fail(const char* what, int flag) const;
  void release();
  void restart(double norm);

  RateSource& source_;
  SUNContext sunctx_ = nullptr;
  N_Vector y_ = nullptr;
  N_Vector dky_ = nullptr;
  SUNNonlinearSolver nls_ = nullptr;
  void* cvode_ = nullptr;
  double restart_drift_;
  double t_ = 0.0;  // CVODE's current internal time
  double norm_drift_ = 0.0;
  OdeCounts banked_;  // counted before the last restart
  char message_[256] = {};
};

}  // namespace poltrack
