#include "framework/core/geodesic.hpp"

#include <cmath>

namespace poltrack {

Stokes slerp_sop(const Stokes& a, const Stokes& b, double f) {
  if (f <= 0.0) return a;
  if (f >= 1.0) return b;
  const Stokes cross = a.cross(b);
  const double s = cross.norm();
  const double omega = std::atan2(s, a.dot(b));  // the angle, accurate at both ends
  // Below 1e-4 rad the chord's point is within 1e-12 of the arc's.
  if (omega < 1e-4) return ((1.0 - f) * a + f * b).normalized();
  Stokes axis;
  if (s > 1e-9 * omega) {
    axis = cross / s;
  } else {  // antipodal: any perpendicular works; a fixed one
    axis = Stokes::UnitX().cross(a);
    if (axis.norm() < 0.5) axis = Stokes::UnitY().cross(a);
    axis.normalize();
  }
  // Rodrigues' rotation of a about the axis (perpendicular to a) by f omega.
  const double t = f * omega;
  return (std::cos(t) * a + std::sin(t) * axis.cross(a)).normalized();
}

}  // namespace poltrack
