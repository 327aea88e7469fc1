// A smooth random rotation rate Omega(t) (rad/s): each component an Ornstein-
// Uhlenbeck process of correlation time tau, sampled exactly on a grid of step
// h = tau / per_tau and joined by a uniform quintic B-spline, so Omega is four
// times continuously differentiable — what a high-order ODE method needs to take
// long steps (a cubic spline's jumps in the third derivative held CVODE's Adams
// method to low orders and short steps). Samples are drawn lazily, forward in time, from the plant's stream, and
// only a window of them is kept: rate(t) may be asked for any t no older than
// kWindow / 2 grid steps behind the newest time asked so far (the ODE solver's
// steps are capped to stay inside it).
//
// The B-spline averages neighbouring samples, which lowers Omega's variance a
// little; the samples are scaled up by the exact factor, so the time average of
// E[Omega_i^2] is sigma^2 (docs/design.md §9).
#pragma once

#include <array>
#include <cstdint>

#include "framework/core/random.hpp"
#include "framework/core/stokes.hpp"

namespace poltrack {

class OuSpline {
 public:
  static constexpr int kWindow = 64;  // samples kept

  // sigma: stationary standard deviation of each component, rad/s; tau > 0, s.
  OuSpline(double sigma, double tau, int per_tau, const RandomStream& rng);

  // Omega(t) for t >= 0; false if t is older than the window.
  bool rate(double t, Eigen::Vector3d& out);
  // The grid step h, s.
  double grid_step() const { return h_; }
  // How far behind the newest time asked rate() stays valid, s.
  double reach_back() const { return (kWindow / 2 - 4) * h_; }

  // The time average over a grid interval of the spline's variance, for samples of
  // unit variance and lag-one correlation r (the scale applied is its inverse root).
  static double spline_variance(double r);

 private:
  void draw_next();
  const Eigen::Vector3d& sample(std::int64_t j) const { return samples_[static_cast<std::size_t>(j) % kWindow]; }

  double h_, inv_h_;
  double keep_, kick_;  // OU update over h: x <- keep x + kick xi
  RandomStream rng_;
  std::array<Eigen::Vector3d, kWindow> samples_{};
  std::int64_t newest_ = -2;  // samples j = newest_ - kWindow + 1 .. newest_ exist (j >= -2)
};

}  // namespace poltrack
