// A control strategy: drives one trial through the environment port.
//
// A strategy is created fresh for each trial from its options and the trial's
// TrialContext, and owns all its per-trial state; its random numbers come only from
// the context's stream (the trial's strategy stream), so a trial replays exactly
// from its key. run() must return once port.done() is
// true, must only emit finite voltages, and must not allocate per period.
#pragma once

#include "framework/core/error.hpp"
#include "framework/loop/port.hpp"
#include "framework/loop/properties.hpp"
#include "framework/loop/trial_context.hpp"

namespace poltrack {

// A strategy broke the contract (e.g. emitted a non-finite voltage), or failed in a
// way that is not the user's: category internal. Strategies may throw it from run().
struct StrategyError : Error {
  explicit StrategyError(const std::string& what) : Error(ErrorCategory::internal, what) {}
};

class Strategy {
 public:
  virtual ~Strategy() = default;
  virtual void run(Port& port) = 0;
  // After run(): the strategy's declared per-trial properties (loop/properties.hpp).
  virtual void report(TrialProperties& /*out*/) const {}
};

}  // namespace poltrack
