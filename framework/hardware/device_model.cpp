#include "framework/hardware/device_model.hpp"

#include <algorithm>
#include <cmath>

namespace poltrack {

std::vector<StageParams> draw_stages(const DeviceOptions& o, RandomStream& rng) {
  std::vector<StageParams> out = o.stages;
  if (!o.spread.any()) return out;
  const StageSpread& s = o.spread;
  for (StageParams& p : out)
    for (auto [x, half] : {std::pair{&p.v_pi, s.v_pi}, std::pair{&p.v0, s.v0}, std::pair{&p.va_bias, s.va_bias},
                           std::pair{&p.vc_bias, s.vc_bias}}) {
      const double u = rng.uniform();  // drawn for every parameter: the order is fixed
      *x += half * (2.0 * u - 1.0);
    }
  return out;
}

std::vector<StageParams> datasheet_stages(const DeviceOptions& o, RandomStream& rng) {
  std::vector<StageParams> out = o.stages;
  if (!(o.datasheet_sd > 0.0)) return out;
  auto keep_sign = [](double drawn, double configured) {
    const double floor = 0.1 * std::abs(configured);
    return configured > 0.0 ? std::max(drawn, floor) : std::min(drawn, -floor);
  };
  for (StageParams& p : out) {
    const StageParams c = p;
    for (double* x : {&p.v_pi, &p.v0, &p.va_bias, &p.vc_bias}) *x += o.datasheet_sd * rng.normal();
    p.v_pi = keep_sign(p.v_pi, c.v_pi);
    p.v0 = keep_sign(p.v0, c.v0);
  }
  return out;
}

DeviceModel::DeviceModel(const DeviceModelContext& ctx) : device_(ctx.stages, ctx.v_limit), drawn_(ctx.stages) {
  bool clipped = false;
  electrodes_ = DeviceModel::command(ctx.initial, clipped);
}

Voltages DeviceModel::command(const Voltages& v, bool& clipped) const {
  Voltages out = v;
  const double lim = device_.v_limit();
  clipped = false;
  for (int i = 0; i < out.count; ++i) {
    clipped = clipped || std::abs(out[i]) > lim;
    out[i] = std::clamp(out[i], -lim, lim);
  }
  return out;
}

}  // namespace poltrack
