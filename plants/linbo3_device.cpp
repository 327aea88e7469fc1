// `linbo3`: the device model of a bulk lithium-niobate controller (docs/design.md §2).
// Its drive chain: the driver's range (clamping, counted as clipped), a bipolar DAC of
// 2^dac_bits codes over +-v_limit, and a first-order electro-optic response of time
// constant tau, updated exactly per period (the command is held for the period and
// the response is linear, so the exact update stands for any number of sub-steps):
//   e <- dac + (e - dac) exp(-T / tau),
// and a fraction f through the period e(f) = dac + (e - dac) exp(-f T / tau).
// Its biases drift as a random walk, b <- b + bias_drift sqrt(T) N(0, 1) per period
// (ziggurat normals from the device stream, Va then Vc, stage by stage): the DC drift
// LiNbO3 electrodes are known for. With every option at 0 it is the pure function.
#include <algorithm>
#include <cmath>

#include "framework/config/registry.hpp"
#include "framework/core/ziggurat_normal.hpp"

namespace poltrack {
namespace {

struct Linbo3Options {
  std::int64_t dac_bits = 0;  // DAC resolution over the range; 0 = exact
  double tau = 0.0;           // s, electro-optic response time; 0 = instant
  double bias_drift = 0.0;    // V/sqrt(s), random walk of every bias
};

class Linbo3Device final : public DeviceModel {
 public:
  Linbo3Device(const Linbo3Options& o, const DeviceModelContext& ctx) : DeviceModel(ctx), rng_(ctx.rng) {
    if (o.tau > 0.0) {
      lag_ = std::exp(-ctx.period_s / o.tau);
      rate_ = -ctx.period_s / o.tau;
    }
    if (o.dac_bits > 0) {
      step_ = 2.0 * ctx.v_limit / std::ldexp(1.0, static_cast<int>(o.dac_bits));
      code_max_ = std::ldexp(1.0, static_cast<int>(o.dac_bits) - 1) - 1.0;
    }
    drift_step_ = o.bias_drift * std::sqrt(ctx.period_s);
    bool clipped = false;
    electrodes_ = command(ctx.initial, clipped);
    if (lag_ == 0.0 && step_ == 0.0 && drift_step_ == 0.0) declare_pure();
  }

  Voltages command(const Voltages& v, bool& clipped) const override {
    Voltages out = DeviceModel::command(v, clipped);
    if (step_ > 0.0)
      for (int i = 0; i < out.count; ++i)
        out[i] = step_ * std::clamp(std::nearbyint(out[i] / step_), -code_max_ - 1.0, code_max_);
    return out;
  }

  bool moves_within() const override { return lag_ > 0.0; }
  // The same first-order response a fraction f through the period.
  void electrodes_at(double f, Voltages& out) const override {
    if (lag_ == 0.0) {
      out = electrodes_;
      return;
    }
    const double decay = f >= 1.0 ? lag_ : std::exp(rate_ * f);
    out.count = dac_.count;
    for (int i = 0; i < dac_.count; ++i) out[i] = dac_[i] + (start_[i] - dac_[i]) * decay;
  }

  void advance(const Voltages& dac) override {
    if (lag_ == 0.0) {
      electrodes_ = dac;
    } else {
      start_ = electrodes_;
      dac_ = dac;
      for (int i = 0; i < dac.count; ++i) electrodes_[i] = dac[i] + (electrodes_[i] - dac[i]) * lag_;
    }
    if (drift_step_ == 0.0) return;
    for (int k = 0; k < device_.stages(); ++k) {
      const double da = drift_step_ * ziggurat_normal(rng_);  // two statements: the order of the draws is fixed
      const double dc = drift_step_ * ziggurat_normal(rng_);
      device_.shift_biases(k, da, dc);
    }
  }

 private:
  double lag_ = 0.0;         // exp(-T / tau); 0 = instant
  double rate_ = 0.0;        // -T / tau
  Voltages start_, dac_;     // with a lag: the electrodes as the period began, and the command it held
  double step_ = 0.0;        // V per DAC code; 0 = exact
  double code_max_ = 0.0;    // highest code, 2^(bits-1) - 1
  double drift_step_ = 0.0;  // V per period, bias_drift sqrt(T)
  RandomStream rng_;
};

}  // namespace

void register_linbo3_device(Registry& r) {
  Schema<Linbo3Options> s;
  s.integer("dac_bits", &Linbo3Options::dac_bits, "bits",
            "DAC resolution over +-v_limit (0 = exact voltages): codes of 2 v_limit / 2^bits", between(0, 32))
      .number("tau", &Linbo3Options::tau, "s", "electro-optic response: first-order lag time constant (0 = instant)",
              between(0, 1))
      .number("bias_drift", &Linbo3Options::bias_drift, "V/sqrt(s)",
              "random walk of every electrode bias (the DC drift of LiNbO3); 0 = none", between(0, 1e4));
  r.devices.add(make_plugin<DeviceModel>(
      "linbo3", "bulk LiNbO3 controller: driver range, DAC, first-order response, drifting biases", s,
      [](const Linbo3Options& o, const DeviceModelContext& ctx) { return std::make_unique<Linbo3Device>(o, ctx); }));
}

}  // namespace poltrack
