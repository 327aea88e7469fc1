#include "framework/core/geodesic.hpp"

#include <cmath>

namespace poltrack {
namespace {

// The unit axis a's great circle toward b turns about, and the angle from a to b.
// Antipodal SOPs turn about a fixed perpendicular of a, so the path is the same for
// any caller.
struct Turn {
  Stokes axis;
  double omega;
};

Turn turn_between(const Stokes& a, const Stokes& b) {
  const Stokes cross = a.cross(b);
  const double s = cross.norm();
  const double omega = std::atan2(s, a.dot(b));  // the angle, accurate at both ends
  if (s > 1e-9 * omega) return {cross / s, omega};
  Stokes axis = Stokes::UnitX().cross(a);
  if (axis.norm() < 0.5) axis = Stokes::UnitY().cross(a);
  return {axis.normalized(), omega};
}

}  // namespace

Stokes slerp_sop(const Stokes& a, const Stokes& b, double f) {
  if (f <= 0.0) return a;
  if (f >= 1.0) return b;
  const Turn turn = turn_between(a, b);
  // Below 1e-4 rad the chord's point is within 1e-12 of the arc's.
  if (turn.omega < 1e-4) return ((1.0 - f) * a + f * b).normalized();
  // Rodrigues' rotation of a about the axis (perpendicular to a) by f omega.
  const double t = f * turn.omega;
  return (std::cos(t) * a + std::sin(t) * turn.axis.cross(a)).normalized();
}

void geodesic_nodes(const Stokes& a, const Stokes& b, std::span<Stokes> nodes) {
  const std::size_t n = nodes.size() - 1;
  nodes[0] = a;
  nodes[n] = b;
  if (n < 2) return;
  const Turn turn = turn_between(a, b);
  const Stokes perp = turn.axis.cross(a);
  // cos and sin of i * step by the angle-addition recurrence: one sincos for the path,
  // and an error of a few ulps per step.
  const double step = turn.omega / static_cast<double>(n);
  const double cs = std::cos(step), sn = std::sin(step);
  double c = 1.0, s = 0.0;
  for (std::size_t i = 1; i < n; ++i) {
    const double ci = c * cs - s * sn;
    s = s * cs + c * sn;
    c = ci;
    nodes[i] = c * a + s * perp;
  }
}

}  // namespace poltrack
