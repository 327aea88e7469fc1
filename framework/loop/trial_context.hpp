// What every plugin of a trial — its strategy, drift plant and target schedule — is
// built with: the trial's shape and the plugin's own random stream.
//
// A plugin is created fresh for each trial from its options and this context, and
// draws random numbers only from `rng` (the strategy, drift or targets stream of
// the trial, docs/design.md §6), so a trial replays exactly from its key.
#pragma once

#include <cstdint>
#include <limits>

#include "framework/core/random.hpp"
#include "framework/core/stokes.hpp"

namespace poltrack {

struct TrialClock {
  double period_s = 1e-6;       // loop period T, s
  std::int64_t periods = 1000;  // periods per trial
};

// What a strategy that is not an oracle is told of the true start SOP: nothing (NaN).
inline Stokes unknown_sop() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return Stokes(nan, nan, nan);
}

struct TrialContext {
  int stages = 1;    // device stages in series
  TrialClock clock;  // the loop period and the trial's length
  RandomStream rng;  // this plugin's stream of the trial
  // The controller's input SOP before period 1: the truth, which plants start from and
  // oracles may read; every other strategy is built with unknown_sop() here.
  Stokes start_sop{0.0, 0.0, 1.0};
  // Sub-intervals of each period the loop asks a drift's path over (Drift::path), for the
  // continuous-time metrics; 0 = never asked.
  int hold_intervals = 0;
};

}  // namespace poltrack
