// Rotations of the Poincaré sphere, and the paper's rotation step: the equatorial
// axis and angle that carry one SOP onto another (docs/design.md §3).
//
// Rotations are unit quaternions (Eigen::Quaterniond), right-handed. Every function
// returns a finite result for every finite input, including all degenerate cases.
#pragma once

#include "framework/core/stokes.hpp"

namespace poltrack {

// The rotation by angle |v| about the axis v/|v|, right-handed; identity for v = 0.
// Uses a series near zero so tiny rotation vectors keep full relative accuracy.
// Inline: it is the inner loop of every device evaluation.
inline Eigen::Quaterniond rotation_from_vector(const Eigen::Vector3d& v) {
  double angle = v.norm();
  // Beyond 1.3e154 the squares overflow: the norm without them (still finite).
  if (!(angle < 1e150)) [[unlikely]]
    angle = std::hypot(v.x(), v.y(), v.z());
  const double half = 0.5 * angle;
  // Both unconditionally, so the compiler makes them one sincos call (glibc's sincos
  // returns the same values as sin and cos; it only shares the argument reduction).
  const double sin_half = std::sin(half), cos_half = std::cos(half);
  // sin(angle/2)/angle, with its Taylor series where the division would lose digits.
  const double k = angle < 1e-4 ? 0.5 - angle * angle / 48.0 : sin_half / angle;
  return Eigen::Quaterniond(cos_half, k * v.x(), k * v.y(), k * v.z());
}

// A rotation about an axis e on the equator (e3 = 0) by theta >= 0.
struct EquatorialRotation {
  Eigen::Vector3d axis{1.0, 0.0, 0.0};  // unit, axis.z() == 0
  double theta = 0.0;                   // rad, in [0, pi]

  double alpha() const;  // Stokes azimuth of the axis, atan2(e2, e1), rad
  double delta() const;  // retardation in waves, theta / 2pi, in [0, 1/2]
  Eigen::Quaterniond rotation() const;
};

// The rotation step of docs/design.md §3: an equatorial axis e and angle theta with
// R(theta, e) from -> to. Both inputs must be unit vectors. When (to - from) is
// parallel to s3 every equatorial axis works; the one perpendicular to the
// equatorial projection of `from` is taken (s1 if `from` is on a pole).
EquatorialRotation equatorial_rotation(const Stokes& from, const Stokes& to);

}  // namespace poltrack
