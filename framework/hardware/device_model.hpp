// The controller as one trial sees it (docs/design.md §2): the true parameters of
// each stage, drawn per trial, and a device model — a plugin, `linbo3` built in — that
// owns the drive chain from a strategy's command to the electrodes and whatever
// state the device has (a response lag, drifting biases).
//
// One period, as the environment runs it:
//   dac = command(v)          // what the driver puts out: clamped, maybe quantized
//   advance(dac)              // the electrodes and the true parameters move
//   s_out = output(s_in)      // R(electrodes; true parameters now) s_in
// With the base class's defaults it is the pure function of device.hpp: the
// electrodes hold the clamped command and the parameters stay put.
// One model per trial; not thread-safe. Random numbers come from the trial's device
// stream only, after the draw of the parameters.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "framework/core/random.hpp"
#include "framework/hardware/device.hpp"

namespace poltrack {

// Half-widths of the uniform spread of each stage parameter about its nominal
// value, drawn per trial (0 = every trial has the nominal module), V.
struct StageSpread {
  double v_pi = 0.0;
  double v0 = 0.0;
  double va_bias = 0.0;
  double vc_bias = 0.0;
  // The half-width of each of StageParams::fields(), in its order.
  static constexpr std::array<double StageSpread::*, 4> members() {
    return {&StageSpread::v_pi, &StageSpread::v0, &StageSpread::va_bias, &StageSpread::vc_bias};
  }
  bool any() const { return v_pi != 0.0 || v0 != 0.0 || va_bias != 0.0 || vc_bias != 0.0; }
  // As options (`scenario.device.spread`): one per stage parameter, named as it is.
  template <class S>
  static void describe(S& s) {
    for (std::size_t i = 0; i < members().size(); ++i)
      s.number(std::string(StageParams::fields()[i].name), members()[i], std::string(StageParams::fields()[i].unit),
               "half-width of the per-trial uniform draw about the nominal value", between(0, kMaxVolts));
  }
};

// What every device model shares: the module's data sheet and its population.
struct DeviceOptions {
  std::vector<StageParams> stages{StageParams{}};  // nominal parameters of each stage, in order
  StageSpread spread;                              // per-trial draw about the nominal values
  double v_limit = 70.0;                           // V, the driver's range +-v_limit
  std::vector<double> initial;                     // V, 2 per stage (Va, Vc); empty = all zero
  // V: the data sheet a strategy knows before its calibration is every configured
  // parameter plus datasheet_sd N(0, 1) per trial, so a fit never starts at the truth.
  double datasheet_sd = 0.5;
  // The section's own scalar keys (its lists, stages and initial, are read by hand;
  // `model` names the device model, whose parameters are the section's other keys).
  template <class S>
  static void describe(S& s) {
    s.number("v_limit", &DeviceOptions::v_limit, "V", "electrodes saturate at +-v_limit (the driver's range)",
             positive_volts())
        .plausible("v_limit", 1, 200)
        .number("datasheet_sd", &DeviceOptions::datasheet_sd, "V",
                "the data sheet's error: a strategy starts from every configured parameter + datasheet_sd N(0, 1) "
                "per trial (what a fit starts from)",
                between(0, kMaxVolts));
  }
};

// The true parameters of one trial's stages: nominal + spread * U(-1, 1), drawn
// from `rng` in stage order (v_pi, v0, va_bias, vc_bias), nothing drawn without spread.
std::vector<StageParams> draw_stages(const DeviceOptions& o, RandomStream& rng);

// One trial's data sheet: the configured parameters + datasheet_sd N(0, 1), drawn from
// `rng` in the same order. A drawn v_pi or v0 keeps its sign and at least a tenth of
// its configured size (a data sheet never says 0 V).
std::vector<StageParams> datasheet_stages(const DeviceOptions& o, RandomStream& rng);

// What a device model is made from per trial.
struct DeviceModelContext {
  std::vector<StageParams> stages{StageParams{}};  // the trial's true parameters, as drawn
  double v_limit = 70.0;                           // V
  Voltages initial = Voltages::zeros(1);           // the command held before period 1
  double period_s = 1e-6;                          // the loop period T, s
  RandomStream rng;                                // the trial's device stream, after the draw
};

class DeviceModel {
 public:
  virtual ~DeviceModel() = default;

  // What the driver puts out for a command; `clipped` tells whether a voltage was
  // beyond the range. Default: every voltage clamped to +-v_limit.
  virtual Voltages command(const Voltages& v, bool& clipped) const;
  // One period with the driver's output `dac` held. Default: the electrodes take it.
  virtual void advance(const Voltages& dac) { electrodes_ = dac; }

  // Continuous time: whether the electrodes move within a period (a response lag);
  // then electrodes_at(f, out) gives them a fraction f in [0, 1] through the period just
  // advanced, the command having reached the driver at its start (f = 1: electrodes()).
  // Default: they take the command at once and hold it all period.
  virtual bool moves_within() const { return false; }
  virtual void electrodes_at(double /*f*/, Voltages& out) const { out = electrodes_; }

  // Whether this trial's command() and advance() are the defaults' (declare_pure):
  // then take_clamped() is the whole drive chain of a period.
  bool pure() const { return pure_; }
  // A pure model's period, inline: the clamped command written once, straight into the
  // electrodes (what command() then advance() do, without the calls and copies);
  // returns the electrodes.
  const Voltages& take_clamped(const Voltages& v, bool& clipped) {
    const double lim = device_.v_limit();
    clipped = false;
    electrodes_.count = v.count;
    for (int i = 0; i < v.count; ++i) {
      clipped = clipped || std::abs(v[i]) > lim;
      electrodes_[i] = std::clamp(v[i], -lim, lim);
    }
    return electrodes_;
  }

  // The trial's true parameters as drawn (before any drift).
  const std::vector<StageParams>& drawn() const { return drawn_; }
  // The true device now.
  const Device& device() const { return device_; }
  const Voltages& electrodes() const { return electrodes_; }
  Stokes output(const Stokes& s_in) const { return device_.apply(electrodes_, s_in); }

 protected:
  // The true device from the drawn stages; the electrodes at the clamped initial command
  // (a model whose command() does more sets them again in its own constructor).
  explicit DeviceModel(const DeviceModelContext& ctx);

  // For a model whose command() and advance() are, in this trial, the defaults' (the
  // linbo3 model with no DAC, lag or drift): the environment then skips the virtual
  // calls. A model that does not call it is always driven through its overrides.
  void declare_pure() { pure_ = true; }

  Device device_;        // a model moves its parameters (set_stage, shift_biases)
  Voltages electrodes_;  // and its electrodes

 private:
  std::vector<StageParams> drawn_;
  bool pure_ = false;
};

}  // namespace poltrack
