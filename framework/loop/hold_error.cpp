#include "framework/loop/hold_error.hpp"

#include <algorithm>
#include <cmath>

namespace poltrack {
namespace {

// The antiderivative of sqrt(a y^2 + m), a > 0, m >= 0.
double root_parabola_integral(double a, double m, double y) {
  const double r = std::sqrt(a * y * y + m);
  const double tail = m > 0.0 ? m / (2.0 * std::sqrt(a)) * std::asinh(std::sqrt(a / m) * y) : 0.0;
  return 0.5 * y * r + tail;
}

// q on a panel, x in [-1, 1]: the parabola a x^2 + b x + c through q(-1), q(0), q(1).
struct Parabola {
  double a, b, c;
  Parabola(double q0, double q1, double q2) : a(0.5 * (q0 + q2) - q1), b(0.5 * (q2 - q0)), c(q1) {}
  double vertex() const { return -b / (2.0 * a); }         // with a > 0
  double minimum() const { return c - 0.25 * b * b / a; }  // with a > 0
};

// The integral over x in [-1, 1] of the chord on a panel whose q at x = -1, 0, 1 is
// q0, q1, q2.
double panel_integral(double q0, double q1, double q2) {
  const Parabola p(q0, q1, q2);
  if (p.a > 0.0) {
    const double shift = -p.vertex(), m = p.minimum();
    // The square root bends where m is small against the parabola's rise over the
    // panel: Simpson's error there is about (a/m)^2 / 90 of the integral.
    if (std::abs(shift) < 2.0 && m < 4.0 * p.a)
      return root_parabola_integral(p.a, std::max(m, 0.0), 1.0 + shift) -
             root_parabola_integral(p.a, std::max(m, 0.0), -1.0 + shift);
  }
  return (std::sqrt(q0) + 4.0 * std::sqrt(q1) + std::sqrt(q2)) / 3.0;
}

// The length of [lo, hi] within [-1, 1].
double within_panel(double lo, double hi) { return std::max(0.0, std::min(hi, 1.0) - std::max(lo, -1.0)); }

// The share of the panel where the parabola through q0, q1, q2 exceeds t.
double share_above(double q0, double q1, double q2, double t) {
  const Parabola p(q0, q1, q2);
  const bool all_above = q0 > t && q1 > t && q2 > t, all_below = q0 <= t && q1 <= t && q2 <= t;
  // Quick answers: a concave (or flat) q above t at the nodes, or a convex one below.
  if (all_above && (p.a <= 0.0 || p.minimum() > t || std::abs(p.vertex()) >= 1.0)) return 1.0;
  if (all_below && p.a >= 0.0) return 0.0;
  const double c = p.c - t;
  if (std::abs(p.a) < 1e-300) {  // linear: above on one side of its root
    const double root = -c / p.b;
    return 0.5 * (p.b > 0.0 ? within_panel(root, 1.0) : within_panel(-1.0, root));
  }
  const double disc = p.b * p.b - 4.0 * p.a * c;
  if (disc <= 0.0) return p.a > 0.0 ? 1.0 : 0.0;
  // Roots without cancellation.
  const double w = -0.5 * (p.b + std::copysign(std::sqrt(disc), p.b));
  double r1 = w / p.a, r2 = w != 0.0 ? c / w : -r1;
  if (r1 > r2) std::swap(r1, r2);
  const double between = within_panel(r1, r2);
  return 0.5 * (p.a > 0.0 ? 2.0 - between : between);
}

}  // namespace

double hold_mean_chord(std::span<const double> q) {
  const std::size_t n = q.size() - 1;
  double chord = 0.0;
  for (std::size_t i = 0; i + 2 <= n; i += 2) chord += panel_integral(q[i], q[i + 1], q[i + 2]);
  return chord / static_cast<double>(n);
}

HoldError integrate_hold(std::span<const double> q, const std::array<double, 2>& thresholds) {
  const std::size_t n = q.size() - 1;
  const double h = 1.0 / static_cast<double>(n);
  const double t0 = thresholds[0] * thresholds[0], t1 = thresholds[1] * thresholds[1];
  double chord = 0.0, power = 0.0, above0 = 0.0, above1 = 0.0, q_max = q[0];
  for (std::size_t i = 0; i + 2 <= n; i += 2) {
    const double q0 = q[i], q1 = q[i + 1], q2 = q[i + 2];
    chord += panel_integral(q0, q1, q2);
    power += (q0 + 4.0 * q1 + q2) / 3.0;
    q_max = std::max({q_max, q1, q2});
    above0 += share_above(q0, q1, q2, t0);
    above1 += share_above(q0, q1, q2, t1);
  }
  HoldError e;
  e.mean_chord = chord * h;
  e.max_chord = std::sqrt(q_max);
  // The passed power 1 - q/4 is linear in q: Simpson's rule on q is its time average.
  e.mean_power = std::clamp(1.0 - 0.25 * power * h, 0.0, 1.0);
  e.frac_above = {2.0 * above0 * h, 2.0 * above1 * h};
  return e;
}

HoldError still_hold(double chord, const std::array<double, 2>& thresholds) {
  HoldError e;
  e.mean_chord = e.max_chord = chord;
  e.still = true;
  e.mean_power = std::clamp((2.0 - chord) * (2.0 + chord) / 4.0, 0.0, 1.0);
  for (std::size_t i = 0; i < 2; ++i) e.frac_above[i] = chord > thresholds[i] ? 1.0 : 0.0;
  return e;
}

}  // namespace poltrack
