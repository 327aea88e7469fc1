#include "app/option_units.hpp"

#include <fmt/format.h>

#include "framework/config/config.hpp"

namespace poltrack {
namespace {

void add(render::OptionUnits& units, const std::string& prefix, const std::vector<ParamInfo>& params) {
  for (const ParamInfo& p : params)
    if (!p.alias && !p.unit.empty()) units.emplace(prefix.empty() ? p.name : prefix + "." + p.name, p.unit);
}

template <class Product>
void add_plugins(render::OptionUnits& units, std::string_view section, const PluginRegistry<Product>& plugins) {
  for (const auto& [name, plugin] : plugins.all()) add(units, fmt::format("{}[{}]", section, name), plugin.params);
}

}  // namespace

render::OptionUnits option_units(const Registry& registry) {
  render::OptionUnits units;
  for (const OptionSection& s : framework_sections()) add(units, s.path, s.params);
  // A manifest's point holds the clock's period as period_s, in its unit.
  if (const auto period = units.find("period"); period != units.end()) units.emplace("period_s", period->second);
  add_plugins(units, "drift", registry.drifts);
  add_plugins(units, "targets", registry.targets);
  add_plugins(units, "device", registry.devices);
  add_plugins(units, "strategy", registry.strategies);
  add_plugins(units, "calibration", registry.calibrations);
  return units;
}

}  // namespace poltrack
