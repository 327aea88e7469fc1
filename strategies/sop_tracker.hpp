// A state-space filter of the controller's input SOP on the sphere (docs/design.md §10,
// `predictive`): an error-state extended Kalman filter with a constant-angular-velocity
// model on SO(3).
//
// State: the SOP s (a unit Stokes vector) and the angular velocity w (rad/s, 3-D) of
// the rotation that moves it, s(t + T) = Exp(w T) s(t). A steady rotation about any
// fixed axis — a great circle or a small one — is then predicted exactly. The
// component of w along s does not move s at once; it is seen as s moves.
// Error state (5-D): the tangent displacement u = (a, b) of s in the basis (e1, e2) of
// its tangent plane (s_true = Exp(s x u) s), and the error of w. The basis is carried
// by the same rotations as s, so the displacement of a rotated SOP keeps its
// coordinates and the state transition is F = [[I2, B], [0, I3]] with
//   B = T [e2'; -e1'] J_l(w T)     (J_l: the left Jacobian of SO(3)),
// exact for any rotation per period (at 1 Mrad/s and T = 1 us it is 1 rad).
// Process noise: sop_noise^2 T on u (diffusion, rad^2/s) and rate_noise^2 T on w (a
// random walk of the rate, (rad/s)^2/s). A measurement is a unit SOP z with noise
// measurement_noise^2 on each tangent axis; its residual is the tangent displacement
// from s to z (the sphere's log map). A residual whose normalized size r' S^-1 r
// exceeds `gate` (chi-square, 2 degrees of freedom) is an outlier: not used.
// Fixed-size, no heap; one tracker per trial, not thread-safe.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "framework/core/stokes.hpp"

namespace poltrack {

struct SopTrackerOptions {
  double period_s = 1e-6;           // T, s
  double measurement_noise = 4e-3;  // rad, per tangent axis
  double sop_noise = 0.0;           // rad/sqrt(s), diffusion of the SOP
  double rate_noise = 1e6;          // rad/s/sqrt(s), random walk of the angular velocity
  double rate_prior = 1e6;          // rad/s, sd of the angular velocity at acquisition
  double gate = 40.0;               // chi-square(2) of an outlier (40: p = 2e-9)
};

class SopTracker {
 public:
  using Matrix5 = Eigen::Matrix<double, 5, 5>;

  explicit SopTracker(const SopTrackerOptions& o = {});

  // Starts over at the SOP z (unit) with zero angular velocity and the prior spread.
  void acquire(const Stokes& z);
  bool acquired() const { return acquired_; }
  // One period of the motion model.
  void predict();
  // A measurement z (unit) of the SOP now. False (and no change) for an outlier.
  bool update(const Stokes& z);
  // The process noise from now on (an online estimate of the motion, motion_noise.hpp).
  void set_motion_noise(double sop_noise, double rate_noise) {
    o_.sop_noise = sop_noise;
    o_.rate_noise = rate_noise;
  }
  // The SOP `periods` (any fraction) periods ahead under the current angular velocity.
  Stokes ahead(double periods) const;

  const Stokes& sop() const { return s_; }
  const Eigen::Vector3d& rate() const { return w_; }
  // The tangent basis (e1, e2) of the error state's displacement at sop().
  const Eigen::Vector3d& e1() const { return e1_; }
  const Eigen::Vector3d& e2() const { return e2_; }
  // The next predict()'s state transition F = [[I2, B], [0, I3]] of the error state.
  Matrix5 transition() const;
  const Matrix5& covariance() const { return p_; }
  // The last update's normalized innovation squared r' S^-1 r (outliers included).
  double nis() const { return nis_; }
  // The angle between the prediction and the last measurement, rad.
  double innovation_angle() const { return innovation_angle_; }

 private:
  SopTrackerOptions o_;
  bool acquired_ = false;
  Stokes s_{0.0, 0.0, 1.0};
  Eigen::Vector3d e1_{1.0, 0.0, 0.0}, e2_{0.0, 1.0, 0.0};  // (e1, e2, s) right-handed
  Eigen::Vector3d w_ = Eigen::Vector3d::Zero();
  Matrix5 p_ = Matrix5::Identity();
  double nis_ = 0.0, innovation_angle_ = 0.0;
  unsigned since_orthonormal_ = 0;  // predictions since the frame was last made orthonormal

  // One period's rotation Exp(w T) and the left Jacobian's coefficients, for the w it
  // was computed with (ahead(1) and the next predict() share it).
  struct Step {
    Eigen::Vector3d w = Eigen::Vector3d::Constant(NAN);
    Eigen::Vector3d phi = Eigen::Vector3d::Zero();
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    double a = 0.5, b = 1.0 / 6.0;
  };
  mutable Step step_;
  const Step& step() const;

  void reorthonormalize();
  // B of the transition for the rotated frame (e1, e2) and the step's rotation.
  static Eigen::Matrix<double, 2, 3> rate_block(const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, const Step& st,
                                                double period_s);
};

}  // namespace poltrack
