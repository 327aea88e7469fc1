// The calibration stage of a strategy (docs/design.md §10): what gives the strategy
// its device parameters. A strategy's `calibration:` section picks one by `method`.
//
// A calibration is created fresh for each trial from its options and a
// CalibrationContext, and reaches the world only through the Port, as a strategy
// does: every probe it applies is one period (phase `calibration`, its error counts).
// The environment runs it before the strategy's first period and again whenever
// due() says so after one of the strategy's periods; between the last probe and the
// strategy's next reading, the strategy's own voltages are applied for one period
// (phase hold), so every reading a strategy gets was taken with its voltages.
// Not thread-safe: one per trial.
#pragma once

#include <vector>

#include "framework/hardware/device.hpp"
#include "framework/loop/port.hpp"
#include "framework/loop/properties.hpp"
#include "framework/loop/trial_context.hpp"

namespace poltrack {

struct CalibrationContext {
  TrialContext trial;                // stages, clock, start SOP; rng: the trial's probe stream
  std::vector<StageParams> nominal;  // the data sheet: the configured stages + the data sheet's error
  double v_limit = 70.0;             // V, the driver's range
  // What an outside calibration of the scenario's stated error would give: the true
  // parameters plus error_mean + error_sd N(0, 1) (scenario.calibration). Only `none`,
  // the model of such a calibration, returns it; a calibration that measures never reads it.
  std::vector<StageParams> prior;
};

class Calibration {
 public:
  virtual ~Calibration() = default;
  // Spends periods through `port` and sets `stages` to what it found; false keeps
  // them as they are (a calibration that learned nothing, or `none`).
  virtual bool calibrate(Port& port, std::vector<StageParams>& stages) = 0;
  // After each period the strategy spent (its reading): calibrate again now?
  virtual bool due(const Reading& /*r*/) { return false; }
  // After the trial: its declared per-trial properties (loop/properties.hpp).
  virtual void report(TrialProperties& /*out*/) const {}
};

}  // namespace poltrack
