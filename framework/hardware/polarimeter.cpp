#include "framework/hardware/polarimeter.hpp"

namespace poltrack {

std::string PolarimeterOptions::validate() const {
  if (!std::isfinite(noise) || noise < 0.0) return "noise must be a finite angle >= 0 rad";
  return {};
}

Stokes Polarimeter::read(const Stokes& s, RandomStream& rng) const {
  if (opt_.noise == 0.0) return s;
  // An orthonormal tangent basis (u, w) at s, built from the axis least aligned with s.
  const Eigen::Vector3d a = std::abs(s.x()) < 0.6   ? Eigen::Vector3d::UnitX()
                            : std::abs(s.y()) < 0.6 ? Eigen::Vector3d::UnitY()
                                                    : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d u = s.cross(a).normalized();
  const Eigen::Vector3d w = s.cross(u);
  const double gu = rng.normal();  // two statements: the order of the draws is fixed
  const double gw = rng.normal();
  const Eigen::Vector3d n = opt_.noise * (gu * u + gw * w);
  const double len = n.norm();
  if (len == 0.0) return s;
  // Exponential map: move |n| rad along the great circle toward n.
  return std::cos(len) * s + (std::sin(len) / len) * n;
}

}  // namespace poltrack
