// Plant interfaces: the fiber's drift of the controller's input SOP, and the
// schedule of target SOPs. Both are created fresh for every trial from their options
// and the trial's TrialContext (its clock, its start SOP and the plugin's random
// stream), hold all their mutable state, and are advanced once per period, in order.
#pragma once

#include <cstdint>
#include <span>

#include "framework/core/error.hpp"
#include "framework/core/geodesic.hpp"
#include "framework/core/stokes.hpp"
#include "framework/loop/properties.hpp"
#include "framework/loop/trial_context.hpp"

namespace poltrack {

// A plant broke the contract (a non-finite or non-unit input SOP or target), or
// failed in a way that is not the user's: category internal. Plants may throw it.
struct PlantError : Error {
  explicit PlantError(const std::string& what) : Error(ErrorCategory::internal, what) {}
};

// The input SOP seen by the controller, s_in(t).
class Drift {
 public:
  virtual ~Drift() = default;
  // Moves to the next control instant (period k = 1, 2, ...) and returns s_in there.
  // A plant may integrate in long stretches and sample here (dense output).
  virtual Stokes advance(std::int64_t period) = 0;
  // Continuous time: after advance(k), the input SOP a fraction f in [0, 1] of the way
  // through the interval from control instant k - 1 to k, where `from` and `to` are the
  // SOPs at its two ends (within(1, ...) is advance(k)'s). A plant with a closed form in
  // time overrides it; the default is the great circle between the two at constant
  // speed (core/geodesic.hpp), exact for a plant that moves so between its samples.
  virtual Stokes within(double f, const Stokes& from, const Stokes& to) const { return slerp_sop(from, to, f); }
  // The same at the n + 1 instants f = i / n, i = 0..n (n = nodes.size() - 1, the
  // context's hold_intervals), for the continuous-time metrics: nodes[0] = from and
  // nodes[n] = to. Returns false, leaving `nodes` untouched, when the input SOP is `to`
  // throughout the interval (a plant that is still, or steps right after a reading).
  // Default: the great circle, as within() (false when from == to).
  virtual bool path(const Stokes& from, const Stokes& to, std::span<Stokes> nodes) {
    if (from == to) return false;
    geodesic_nodes(from, to, nodes);
    return true;
  }
  // After period k's reading: the true chord error |s_out - target| there, for plants
  // whose properties are the loop's response to their own motion (the speed at which
  // tracking breaks down under a ramp, the recovery from a transient).
  virtual void observe(std::int64_t /*period*/, double /*chord_error*/) {}
  // Right after advance(k): whether a transient (an event the framework times the
  // loop's recovery from, the recorder's transient metrics) began at period k.
  virtual bool transient_began() const { return false; }
  // After the trial: the plant's declared per-trial properties (loop/properties.hpp).
  virtual void report(TrialProperties& /*out*/) const {}
};

// The target SOP the controller must reach.
class TargetSchedule {
 public:
  virtual ~TargetSchedule() = default;
  // The target in force at period k = 1, 2, ... (called in order).
  virtual Stokes advance(std::int64_t period) = 0;
  // After the trial: the plant's declared per-trial properties (loop/properties.hpp).
  virtual void report(TrialProperties& /*out*/) const {}
};

}  // namespace poltrack
