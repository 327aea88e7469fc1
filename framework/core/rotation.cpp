#include "framework/core/rotation.hpp"

#include <cmath>
#include <numbers>

namespace poltrack {

double EquatorialRotation::alpha() const { return std::atan2(axis.y(), axis.x()); }

double EquatorialRotation::delta() const { return theta / (2.0 * std::numbers::pi); }

Eigen::Quaterniond EquatorialRotation::rotation() const { return rotation_from_vector(theta * axis); }

namespace {

// |(x, y, 0)|. The squares underflow below ~1.5e-154 (the norm of an axis of 1e-160
// came out 4% off, and the step missed its target): hypot there, the plain sum of
// squares elsewhere (it is what every trial has always computed).
double planar_norm(const Eigen::Vector3d& e) {
  const double n = e.norm();
  return n > 1e-150 && n < 1e150 ? n : std::hypot(e.x(), e.y());
}

}  // namespace

EquatorialRotation equatorial_rotation(const Stokes& from, const Stokes& to) {
  const Eigen::Vector3d d = to - from;
  // e = normalize(d x s3) = normalize(d2, -d1, 0).
  Eigen::Vector3d e(d.y(), -d.x(), 0.0);
  double n = planar_norm(e);
  if (!(n > 1e-290)) {
    // d parallel to s3: any equatorial axis is valid. Taking it perpendicular to
    // the projection of `from` makes e . from = e . to = 0, a great circle.
    e = Eigen::Vector3d(-from.y(), from.x(), 0.0);
    n = planar_norm(e);
    if (!(n > 1e-290)) {
      e = Eigen::Vector3d(1.0, 0.0, 0.0);
      n = 1.0;
    }
  }
  e /= n;

  const double c = 0.5 * (e.dot(from) + e.dot(to));
  const Eigen::Vector3d p1 = from - c * e;
  const Eigen::Vector3d p2 = to - c * e;
  double theta = std::atan2(e.dot(p1.cross(p2)), p1.dot(p2));
  if (theta < 0.0) {
    theta = -theta;
    e = -e;
  }
  EquatorialRotation r;
  r.axis = e;
  r.theta = theta;
  return r;
}

}  // namespace poltrack
