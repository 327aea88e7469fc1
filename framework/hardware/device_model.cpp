#include "framework/hardware/device_model.hpp"

#include <algorithm>
#include <cmath>

namespace poltrack {

std::vector<StageParams> draw_stages(const DeviceOptions& o, RandomStream& rng) {
  std::vector<StageParams> out = o.stages;
  if (!o.spread.any()) return out;
  for (StageParams& p : out)
    for (std::size_t i = 0; i < StageParams::fields().size(); ++i) {
      const double u = rng.uniform();  // drawn for every parameter: the order is fixed
      p.*StageParams::fields()[i].member += o.spread.*StageSpread::members()[i] * (2.0 * u - 1.0);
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
    visit_fields(p, [&](const auto&, double& x) { x += o.datasheet_sd * rng.normal(); });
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
