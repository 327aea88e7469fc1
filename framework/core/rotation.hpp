// Rotations of the Poincaré sphere, and the paper's rotation step: the equatorial
// axis and angle that carry one SOP onto another (docs/design.md §3).
//
// Rotations are unit quaternions (Eigen::Quaterniond), right-handed. Every function
// returns a finite result for every finite input, including all degenerate cases.
#pragma once

#include "framework/core/fast_sincos.hpp"
#include "framework/core/stokes.hpp"

namespace poltrack {

// |v| as rotation_from_vector takes it: beyond 1.3e154 the squares overflow, and the
// norm is taken without them (still finite).
inline double rotation_angle(const Eigen::Vector3d& v) {
  const double angle = v.norm();
  return angle < 1e150 ? angle : std::hypot(v.x(), v.y(), v.z());
}

// The rotation by `angle` = rotation_angle(v) about v/|v|, from sin and cos of angle/2:
// the last step of rotation_from_vector, apart for the callers that evaluate many
// rotations in lockstep (Device::apply_central).
inline Eigen::Quaterniond rotation_from_vector(const Eigen::Vector3d& v, double angle, double sin_half,
                                               double cos_half) {
  // sin(angle/2)/angle, with its Taylor series where the division would lose digits.
  const double k = angle < 1e-4 ? 0.5 - angle * angle / 48.0 : sin_half / angle;
  return Eigen::Quaterniond(cos_half, k * v.x(), k * v.y(), k * v.z());
}

// The rotation by angle |v| about the axis v/|v|, right-handed; identity for v = 0.
// Uses a series near zero so tiny rotation vectors keep full relative accuracy.
// Inline: it is the inner loop of every device evaluation.
inline Eigen::Quaterniond rotation_from_vector(const Eigen::Vector3d& v) {
  const double angle = rotation_angle(v);
  double sin_half, cos_half;
  fast_sincos(0.5 * angle, sin_half, cos_half);
  return rotation_from_vector(v, angle, sin_half, cos_half);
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
