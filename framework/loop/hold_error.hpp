// The error a receiver sees through one hold — the interval a setting holds, from one
// reading to the next — from the output SOP at n + 1 equally spaced instants of it
// (docs/design.md §4, continuous time).
//
// The chord |s_out(t) - target| is the square root of q = |s_out(t) - target|^2, which
// is smooth in time while the chord itself has a kink wherever it touches zero (every
// period, for a tracker that aims inside the hold). So the time average is taken panel
// by panel (two sub-intervals each): q is fitted by the parabola through its three
// nodes, and where that parabola has its minimum in or near the panel and low enough
// for the square root to bend, sqrt(parabola) is integrated exactly; elsewhere
// Simpson's rule on the chord. The error is then that of the parabola: for a steady
// rotation by phi = w T over the hold, 8 intervals are within 2e-4 of the closed-form
// average for phi <= 0.3 rad and within 4e-3 up to phi = pi/2, falling as 1/n^2
// (tests/test_hold_error.cpp).
#pragma once

#include <array>
#include <span>

namespace poltrack {

struct HoldError {
  double mean_chord = 0.0;  // the chord's time average over the hold
  double max_chord = 0.0;   // the largest chord at the nodes
  // The time average of (1 + s_out . target) / 2: the share of the light's power a
  // polarizer aligned with the target passes, as a detector integrating the hold sees it.
  double mean_power = 1.0;
  std::array<double, 2> frac_above{};  // the share of the hold with chord > each threshold
  bool still = false;                  // the output held one SOP: all of it is its sampled chord's
};

// From q[i] = |s_out(t_i) - target|^2, the chord squared, at t_i = i / n of the hold,
// n = q.size() - 1 even and >= 2 (each in [0, 4]); `thresholds` are chords in (0, 2].
// The shares above a threshold are those of each panel's parabola.
HoldError integrate_hold(std::span<const double> q, const std::array<double, 2>& thresholds);

// integrate_hold()'s mean_chord alone.
double hold_mean_chord(std::span<const double> q);

// A hold whose output is the same SOP throughout, at `chord` from the target.
HoldError still_hold(double chord, const std::array<double, 2>& thresholds);

}  // namespace poltrack
