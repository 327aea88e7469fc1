// States of polarization on the Poincaré sphere and the three error measures.
//
// A state of polarization (SOP) is a unit Stokes vector s = (s1, s2, s3):
// s1 horizontal(+)/vertical(-), s2 diagonal(+)/anti-diagonal(-), s3 right/left
// circular. All functions here are pure and thread-safe.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace poltrack {

using Stokes = Eigen::Vector3d;

inline bool all_finite(const Stokes& s) { return std::isfinite(s.x()) && std::isfinite(s.y()) && std::isfinite(s.z()); }

// Normalizes s onto the sphere. A reading that cannot name a direction (zero,
// subnormal or non-finite) has no defined SOP; the caller gets `fallback` and
// false so it can decide what a missing reading means for it.
inline bool normalize_sop(const Stokes& s, const Stokes& fallback, Stokes& out) {
  if (!all_finite(s)) {
    out = fallback;
    return false;
  }
  const double n = s.norm();
  if (n > 1e-150 && n < 1e150) [[likely]] {
    out = s / n;
    return true;
  }
  // Where the squares under- or overflow: scaled by the largest component first.
  const double m = s.cwiseAbs().maxCoeff();
  const Stokes u = m > 0.0 ? Stokes(s / m) : s;
  const double nu = u.norm();
  if (!(m > 0.0) || !(m * nu > 1e-300)) {
    out = fallback;
    return false;
  }
  out = u / nu;
  return true;
}

// chord = |s - t|, in [0, 2]: the paper's error and the hybrid's switching measure.
inline double chord_error(const Stokes& s, const Stokes& t) { return (s - t).norm(); }

// angle = 2 asin(chord/2), in [0, pi] rad: the great-circle distance on the sphere.
inline double angle_from_chord(double chord) {
  const double h = chord / 2.0;
  return 2.0 * std::asin(h >= 1.0 ? 1.0 : h);
}

// penalty_db = -10 log10(1 - chord^2/4): power lost behind an ideal polarizer aligned
// with the target. The kept fraction (2 - c)(2 + c)/4 is floored at 1e-16, so an
// antipodal output reads as kMaxPenaltyDb = 160 dB instead of infinity.
inline constexpr double kMaxPenaltyDb = 160.0;
inline double penalty_db_from_chord(double chord) {
  const double kept = (2.0 - chord) * (2.0 + chord) / 4.0;
  return kept > 1e-16 ? -10.0 * std::log10(kept) : kMaxPenaltyDb;
}

}  // namespace poltrack
