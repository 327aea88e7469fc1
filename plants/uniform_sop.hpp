// A SOP drawn uniformly on the Poincaré sphere (the SOP of a Haar-random fiber),
// from two uniforms of the plant's stream: z uniform in (-1, 1), azimuth uniform.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

#include "framework/core/random.hpp"
#include "framework/core/stokes.hpp"

namespace poltrack {

inline Stokes uniform_sop(RandomStream& rng) {
  const double z = 2.0 * rng.uniform() - 1.0;
  const double phi = 2.0 * std::numbers::pi * rng.uniform();
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace poltrack
