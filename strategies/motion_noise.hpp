// The predictive tracker's online estimate of how its input SOP moves (docs/design.md
// §10): the diffusion of the SOP and the random walk of its angular velocity, from the
// autocovariances of the second differences of the estimated SOPs — the
// autocovariance least-squares idea of Odelson, Rajamani and Rawlings (2006), in the
// closed form this model allows.
//
// With z_k the estimate of period k, d_k = z_{k-1} x z_k its increment (a rotation
// vector), and g_k = d_k - d_{k-1}, the model — increment w_k T + diffusion eta_k
// (variance q_s T per tangent axis), w a random walk (q_w T per period), measurement
// noise e_k (sigma^2 per axis) — gives per axis
//   E|g_k|^2 / 2          = q_w T^3 + 2 q_s T + 6 sigma^2
//   E g_k . g_(k-1) / 2   =         -   q_s T - 4 sigma^2
//   E g_k . g_(k-2) / 2   =                       sigma^2,
// so q_s T = -c1 - 4 c2 and q_w T^3 = c0 + 2 c1 + 2 c2 for the running means c0, c1,
// c2: a steady rotation (c1 = -4 c2) has no diffusion, a random walk (c0 + 2 c1 + 2 c2
// = 0) no persistent rate, whatever the noise. The means are exponentially weighted
// over `memory` estimates, so the tracker follows a drift whose statistics change;
// values below zero (sampling noise) are clamped to zero.
// Fixed-size, no heap; not thread-safe.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "framework/core/stokes.hpp"

namespace poltrack {

class MotionNoise {
 public:
  explicit MotionNoise(double memory) : alpha_(1.0 / memory) {}

  // A valid estimate (unit). The chain of differences restarts after a gap().
  void add(const Stokes& z) {
    if (chain_ >= 1) {
      const Stokes d = z_prev_.cross(z);
      if (chain_ >= 2) {
        const Stokes g = d - d_prev_;
        if (chain_ >= 4) {
          mix(c_[0], g.squaredNorm());
          mix(c_[1], g.dot(g1_));
          mix(c_[2], g.dot(g2_));
          ++samples_;
        }
        g2_ = g1_;
        g1_ = g;
      }
      d_prev_ = d;
    }
    z_prev_ = z;
    chain_ = std::min(chain_ + 1, 4);
  }
  // A period without an estimate: differences do not span it.
  void gap() { chain_ = 0; }

  std::int64_t samples() const { return samples_; }
  // The running mean of g_k . g_(k-lag), lag 0, 1 or 2.
  double autocovariance(int lag) const { return c_[lag]; }
  // Diffusion of the SOP, rad/sqrt(s), and random walk of its angular velocity, rad/s/sqrt(s).
  double sop_noise(double period_s) const { return std::sqrt(std::max(0.0, -c_[1] - 4.0 * c_[2]) * 0.5 / period_s); }
  double rate_noise(double period_s) const {
    return std::sqrt(std::max(0.0, c_[0] + 2.0 * c_[1] + 2.0 * c_[2]) * 0.5 / (period_s * period_s * period_s));
  }

 private:
  // The first samples are averaged equally, then exponentially (no start-up bias).
  void mix(double& c, double x) const {
    const double a = std::max(alpha_, 1.0 / static_cast<double>(samples_ + 1));
    c += a * (x - c);
  }

  double alpha_;
  Stokes z_prev_ = Stokes::Zero(), d_prev_ = Stokes::Zero(), g1_ = Stokes::Zero(), g2_ = Stokes::Zero();
  double c_[3] = {0.0, 0.0, 0.0};
  int chain_ = 0;
  std::int64_t samples_ = 0;
};

}  // namespace poltrack
