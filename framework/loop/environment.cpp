#include "framework/loop/environment.hpp"
#include "framework/loop/stage_properties.hpp"

#include "framework/core/stop_signal.hpp"

#include <fmt/format.h>

#include <cmath>
#include <optional>

namespace poltrack {

SimEnvironment::SimEnvironment(EnvironmentSetup setup) : setup_(std::move(setup)) {
  s_in_ = setup_.s_in0;
  s_out_ = setup_.device->output(s_in_);
  reading_.applied = setup_.device->electrodes();
  reading_.sop = s_out_;
  setup_.polarimeter.start(s_out_);
  recorder_.start(setup_.clock.periods, setup_.trace, setup_.recovery);
  s_in_read_ = s_in_;
  if (const std::int64_t latency = setup_.polarimeter.options().latency; latency > 0)
    s_in_history_.assign(static_cast<std::size_t>(latency) + 1, s_in_);
  if (setup_.hold_intervals > 0) {
    nodes_.resize(static_cast<std::size_t>(setup_.hold_intervals) + 1);
    outputs_.resize(nodes_.size());
    chord_sq_.resize(nodes_.size());
  }
  if (setup_.calibration) calibrate();
}

void SimEnvironment::calibrate() {
  calibrating_ = true;
  std::vector<StageParams> stages;
  for (int k = 0; k < setup_.calibrated_device.stages(); ++k) stages.push_back(setup_.calibrated_device.stage(k));
  if (setup_.calibration->calibrate(*this, stages)) {
    for (int k = 0; k < setup_.calibrated_device.stages() && k < static_cast<int>(stages.size()); ++k)
      setup_.calibrated_device.set_stage(k, stages[static_cast<std::size_t>(k)]);
    truth_at_fit_.clear();
    for (int k = 0; k < setup_.device->device().stages(); ++k)
      truth_at_fit_.push_back(setup_.device->device().stage(k));
  }
  calibrating_ = false;
}

void SimEnvironment::report_calibration(TrialProperties& out, bool errors) const {
  if (setup_.calibration) setup_.calibration->report(out);
  if (!errors) return;
  std::vector<StageParams> estimated;
  for (std::size_t k = 0; k < truth_at_fit_.size(); ++k)
    estimated.push_back(setup_.calibrated_device.stage(static_cast<int>(k)));
  report_calibration_errors(estimated, truth_at_fit_, out);
}

const Reading& SimEnvironment::measure(const Voltages& v, Phase phase) {
  if (done()) return reading_;
  if (v.count != setup_.initial_voltages.count || !v.finite())
    throw StrategyError(fmt::format("strategy emitted {} voltages at period {}",
                                    v.count != setup_.initial_voltages.count ? "the wrong number of" : "non-finite",
                                    period_ + 1));
  bool clipped = false;
  DeviceModel& device = *setup_.device;
  std::optional<Voltages> held;  // only a strategy that drives fewer stages than there are needs one
  if (!calibrating_ && setup_.driven_stages < v.stages()) held = held_undriven(v);
  const Voltages& command = held ? *held : v;
  // The jump is judged against the voltages applied last period, before they are replaced.
  const Voltages& applied =
      device.pure() ? device.take_clamped(command, clipped) : (next_applied_ = device.command(command, clipped));
  const bool jumped = device.device().equivalent_jump(reading_.applied, applied);
  reading_.applied = applied;
  const std::int64_t k = ++period_;
  // Every 256 periods, about a quarter of a millisecond of the reference loop.
  if ((k & 255) == 0 && stop_signal() != 0) interrupted_ = true;
  const Stokes t = setup_.targets->advance(k);
  const bool moved = !has_target_ || t != target_;
  target_ = t;
  has_target_ = true;
  const Stokes s_in = has_next_ ? next_ : setup_.drift->advance(k);
  const bool transient = has_next_ ? next_transient_ : setup_.drift->transient_began();
  has_next_ = false;
  // Plants hold their states for many periods: a state equal to the one checked
  // the period before is not checked again (k == 1 checks both).
  const bool check = k == 1 || moved || s_in != s_in_;
  const Stokes from = s_in_;
  s_in_ = s_in;
  if (s_in_history_.empty()) {
    s_in_read_ = s_in_;
  } else {  // the reading of period k describes period k - L
    const std::size_t n = s_in_history_.size();
    s_in_history_[static_cast<std::size_t>(k) % n] = s_in_;
    s_in_read_ = s_in_history_[static_cast<std::size_t>(k + 1) % n];
  }
  auto unit = [](const Stokes& s) { return all_finite(s) && std::abs(s.norm() - 1.0) < 1e-9; };
  if (check && (!unit(s_in_) || !unit(target_)))
    throw PlantError(
        fmt::format("the {} is not a unit Stokes vector at period {}", unit(s_in_) ? "target" : "input SOP", k));
  if (!device.pure()) device.advance(reading_.applied);  // a pure model's electrodes already hold it
  s_out_ = device.output(s_in_);
  const Hold path = setup_.hold_intervals > 0 ? hold_path(from) : Hold{};
  const Stokes read = path.moving || path.lag ? window_output(path) : s_out_;
  reading_.valid = setup_.polarimeter.measure(k, read, setup_.polarimeter_rng, reading_.sop);
  reading_.target = target_;
  reading_.period = k;
  const double chord = chord_error(s_out_, target_);
  HoldError hold;
  if (setup_.hold_intervals > 0) hold = hold_error(path, chord);
  recorder_.record(k, PeriodRecord{&s_in_, &s_out_, &reading_.sop, &target_, &reading_.applied, chord,
                                   setup_.hold_intervals > 0 ? &hold : nullptr, phase, moved, transient, clipped,
                                   jumped, !reading_.valid});
  setup_.drift->observe(k, setup_.hold_intervals > 0 ? hold.mean_chord : chord);
  if (!calibrating_ && setup_.calibration && setup_.calibration->due(reading_)) {
    calibrate();
    calibrating_ = true;  // the period back to the strategy's voltages is not the strategy's own
    measure(held_undriven(v), Phase::hold);
    calibrating_ = false;
  }
  return reading_;
}

SimEnvironment::Hold SimEnvironment::hold_path(const Stokes& from) {
  const DeviceModel& device = *setup_.device;
  const Hold h{setup_.drift->path(from, s_in_, nodes_), device.moves_within()};
  if (h.moving)
    for (const Stokes& s : nodes_)
      if (!(std::abs(s.squaredNorm() - 1.0) < 2e-9))
        throw PlantError(fmt::format("the drift's path is not on the unit sphere within period {}", period_));
  if (h.lag) {
    const double n = static_cast<double>(setup_.hold_intervals);
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      device.electrodes_at(static_cast<double>(i) / n, node_electrodes_);
      outputs_[i] = device.device().apply(node_electrodes_, h.moving ? nodes_[i] : s_in_);
    }
  }
  return h;
}

Stokes SimEnvironment::window_output(const Hold& h) const {
  const double window = setup_.polarimeter.options().window;
  if (!(window > 0.0)) return s_out_;
  // Without a lag one rotation holds the period: the mean of R s_in(t) is R of the mean.
  return h.lag ? window_mean(outputs_, window) : setup_.device->output(window_mean(nodes_, window));
}

HoldError SimEnvironment::hold_error(const Hold& h, double chord) {
  const std::array<double, 2>& thresholds = setup_.recovery.chord;
  if (!h.moving && !h.lag) return still_hold(chord, thresholds);
  if (!h.lag) {
    // One rotation for the period: |R s_in(t) - target| = |s_in(t) - R^T target|.
    const DeviceModel& device = *setup_.device;
    const Stokes u = device.device().invert(device.electrodes(), target_);
    for (std::size_t i = 0; i < nodes_.size(); ++i) chord_sq_[i] = (nodes_[i] - u).squaredNorm();
  } else {
    for (std::size_t i = 0; i < outputs_.size(); ++i) chord_sq_[i] = (outputs_[i] - target_).squaredNorm();
  }
  return integrate_hold(chord_sq_, thresholds);
}

Voltages SimEnvironment::held_undriven(const Voltages& v) const {
  if (setup_.driven_stages >= v.stages()) return v;
  Voltages held = v;
  for (int i = 2 * setup_.driven_stages; i < held.count; ++i) held[i] = setup_.initial_voltages[i];
  return held;
}

Stokes SimEnvironment::oracle_lookahead() {
  oracle_used_ = true;
  if (done()) return s_in_;
  if (!has_next_) {
    next_ = setup_.drift->advance(period_ + 1);
    next_transient_ = setup_.drift->transient_began();
    has_next_ = true;
  }
  return next_;
}

OracleView SimEnvironment::oracle() {
  oracle_used_ = true;
  return OracleView{&s_in_, &setup_.device->device(), &s_in_read_};
}

void SimEnvironment::oracle_hold_path(std::span<Stokes> nodes) {
  const Stokes next = oracle_lookahead();
  if (done() || !setup_.drift->path(s_in_, next, nodes)) std::fill(nodes.begin(), nodes.end(), next);
}

}  // namespace poltrack
