// Plant interfaces: the fiber's drift of the controller's input SOP, and the
// schedule of target SOPs. Both are created fresh for every trial (all their
// mutable state is per trial) and advanced once per period, in order.
#pragma once

#include <cstdint>

#include "framework/core/error.hpp"
#include "framework/core/random.hpp"
#include "framework/core/stokes.hpp"

namespace poltrack {

// A plant broke the contract (a non-finite or non-unit input SOP or target), or
// failed in a way that is not the user's: category internal. Plants may throw it.
struct PlantError : Error {
  explicit PlantError(const std::string& what) : Error(ErrorCategory::internal, what) {}
};

struct TrialClock {
  double period_s = 1e-6;       // loop period T, s
  std::int64_t periods = 1000;  // periods per trial
};

// The input SOP seen by the controller, s_in(t).
class Drift {
 public:
  virtual ~Drift() = default;
  // Called once before period 1 with the trial's drift stream.
  virtual void start(const Stokes& s0, const TrialClock& clock, RandomStream rng) = 0;
  // Moves to the next control instant (period k = 1, 2, ...) and returns s_in there.
  // A plant may integrate in long stretches and sample here (dense output).
  virtual Stokes advance(std::int64_t period) = 0;
};

// The target SOP the controller must reach.
class TargetSchedule {
 public:
  virtual ~TargetSchedule() = default;
  virtual void start(const TrialClock& clock, RandomStream rng) = 0;
  // The target in force at period k = 1, 2, ... (called in order).
  virtual Stokes advance(std::int64_t period) = 0;
};

}  // namespace poltrack
