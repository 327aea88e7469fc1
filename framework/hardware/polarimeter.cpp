#include "framework/hardware/polarimeter.hpp"

#include <cmath>
#include <numbers>

namespace poltrack {

std::string PolarimeterOptions::validate() const {
  // Beyond pi rad per axis a reading says nothing about the state (and noise * N(0,1)
  // could overflow).
  if (!(noise >= 0.0 && noise <= std::numbers::pi)) return "noise must be an angle in [0, pi] rad";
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
