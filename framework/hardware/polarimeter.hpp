// The polarimeter: reads the controller's output SOP.
//
// Noise model: the reading is the true SOP moved along the sphere by a tangent
// vector whose two components are independent N(0, noise^2), noise in rad; the
// angular error is then Rayleigh-distributed with mode `noise` (rms sqrt(2) noise).
// With noise = 0 the reading is exact and consumes no random numbers.
// Configuration only; thread-safe. The random stream belongs to the caller's trial.
#pragma once

#include <string>

#include "framework/core/random.hpp"
#include "framework/core/stokes.hpp"

namespace poltrack {

struct PolarimeterOptions {
  double noise = 0.0;  // rad, standard deviation per tangent axis
  std::string validate() const;
};

class Polarimeter {
 public:
  explicit Polarimeter(PolarimeterOptions o = {}) : opt_(o) {}
  const PolarimeterOptions& options() const { return opt_; }
  Stokes read(const Stokes& s_true, RandomStream& rng) const;

 private:
  PolarimeterOptions opt_;
};

}  // namespace poltrack
