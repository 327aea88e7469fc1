// The simulated environment: plant (drift, target schedule), true device,
// polarimeter, clock and recorder behind the Port of port.hpp.
//
// One period, as measure(v, phase) runs it (the reference code's order, §5):
//   if the trial is over: return the last reading
//   v = v with undriven stages held       // the strategy's stages only (not while calibrating)
//   applied = device.command(v)           // the driver's range, the DAC's codes
//   k = k + 1
//   t = targets.advance(k)                // may switch the target
//   s_in = drift.advance(k)               // may drift the input SOP
//   device.advance(applied)               // electrodes through the lag, biases drift
//   s_out = R(electrodes; true device) s_in
//   path = s_in(t), electrodes(t)          // the drift's path and the lag through the period
//   reading = polarimeter.measure(k, s_out) // s_out: its mean over the window, if it integrates;
//                                           // then its flaws; noise, loss from its stream
//   hold = the error through the period   // on that path
//   record chord |s_out - t|, hold etc.   // the true error, before the strategy acts
//   drift.observe(k, chord)               // for plants that measure the loop's response
//   return reading
// A calibration (loop/calibration.hpp) runs in the constructor, before the strategy's
// first period, and again whenever it is due after one of the strategy's periods; then
// the strategy's voltages are applied for one more period (phase hold) so the reading
// it gets was taken with them.
// One environment per trial; not thread-safe.
#pragma once

#include <algorithm>
#include <memory>

#include "framework/hardware/device_model.hpp"
#include "framework/hardware/polarimeter.hpp"
#include "framework/loop/calibration.hpp"
#include "framework/loop/hold_error.hpp"
#include "framework/loop/plant.hpp"
#include "framework/loop/port.hpp"
#include "framework/loop/recorder.hpp"
#include "framework/loop/strategy.hpp"
#include "framework/loop/window_mean.hpp"

namespace poltrack {

struct EnvironmentSetup {
  TrialClock clock;
  std::unique_ptr<DeviceModel> device;       // the true device, its drive chain and its state
  Device calibrated_device;                  // what the strategy believes before its calibration ran
  std::unique_ptr<Calibration> calibration;  // run before the strategy's first period, then when due
  Polarimeter polarimeter;
  Stokes s_in0{0.0, 0.0, 1.0};
  Voltages initial_voltages = Voltages::zeros(1);
  int driven_stages = kMaxStages;           // the strategy's (default all); the rest hold initial_voltages
  std::unique_ptr<Drift> drift;             // built with the trial's drift stream
  std::unique_ptr<TargetSchedule> targets;  // built with the trial's targets stream
  RandomStream polarimeter_rng;
  bool trace = false;
  RecoveryThresholds recovery;  // the chords recovery after target changes is timed to
  // Sub-intervals of each period the continuous-time metrics integrate over (even;
  // 0 = none: those metrics are NaN). The drift is built with the same number.
  int hold_intervals = 0;
};

class SimEnvironment final : public Port {
 public:
  explicit SimEnvironment(EnvironmentSetup setup);

  const Reading& measure(const Voltages& v, Phase phase) override;
  // A stop asked for by a signal (core/stop_signal.hpp) ends the trial early, as if
  // its periods were over, so every strategy returns as it does at a trial's end; the
  // caller sees interrupted() and keeps nothing of it.
  bool done() const override { return period_ >= setup_.clock.periods || interrupted_; }
  bool interrupted() const { return interrupted_; }
  const Voltages& initial_voltages() const override { return setup_.initial_voltages; }
  int driven_stages() const override { return std::min(setup_.driven_stages, setup_.initial_voltages.stages()); }
  const Device& calibrated_device() const override { return setup_.calibrated_device; }
  OracleView oracle() override;
  // Advances the drift one period early (the same calls in the same order: the
  // next measure() uses what it returned).
  Stokes oracle_lookahead() override;
  // The drift's path from this period's input SOP to the next one's (after the lookahead).
  void oracle_hold_path(std::span<Stokes> nodes) override;

  bool oracle_used() const { return oracle_used_; }
  const Drift& drift() const { return *setup_.drift; }
  const TargetSchedule& targets() const { return *setup_.targets; }
  const DeviceModel& device() const { return *setup_.device; }
  // The calibration's own properties and the error of its estimates against the true
  // parameters when its last successful calibration ended (a measuring calibration).
  void report_calibration(TrialProperties& out, bool errors) const;
  std::int64_t period() const { return period_; }
  Recorder& recorder() { return recorder_; }

 private:
  EnvironmentSetup setup_;
  Recorder recorder_;
  Reading reading_;
  Stokes s_in_, target_, s_out_;
  bool has_target_ = false;
  bool oracle_used_ = false;
  bool calibrating_ = false;
  bool has_next_ = false;  // next_ is the drift's input SOP of period period_ + 1
  Stokes next_;
  Voltages next_applied_;                  // an impure model's command of this period
  bool next_transient_ = false;            // a transient began at period period_ + 1
  std::vector<StageParams> truth_at_fit_;  // the true stages when the last calibration ended

  std::vector<Stokes> nodes_;     // the input SOP through the period, hold_intervals + 1 instants
  std::vector<Stokes> outputs_;   // the output SOP at those instants, with a lag
  std::vector<double> chord_sq_;  // |s_out - target|^2 at those instants
  Voltages node_electrodes_;
  // The input SOPs of the last L + 1 periods (L the polarimeter's latency), for the
  // oracle's view of the truth as of the newest reading; empty without latency.
  std::vector<Stokes> s_in_history_;
  Stokes s_in_read_;

  void calibrate();
  // What moves within the period just advanced, whose input SOP began at `from`: the
  // drift (nodes_ holds its path) and the electrodes (outputs_ the output SOP then).
  struct Hold {
    bool moving = false;
    bool lag = false;
  };
  Hold hold_path(const Stokes& from);
  // What an integrating polarimeter reads of that period (the output at its end
  // without a window).
  Stokes window_output(const Hold& h) const;
  // The error through the period; `chord` is the sampled one (at its end).
  HoldError hold_error(const Hold& h, double chord);
  // `v` with the stages beyond the strategy's at their initial voltages.
  Voltages held_undriven(const Voltages& v) const;
  std::int64_t period_ = 0;
  bool interrupted_ = false;
};

}  // namespace poltrack
