// The strategy list of a configuration, each entry multiplied out over its own
// parameter sweeps, with its calibration.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "framework/config/config.hpp"
#include "framework/config/registry.hpp"

namespace poltrack {

std::vector<StrategySpec> build_strategies(const Tree& n, const Where& w, const Registry& reg,
                                           std::vector<std::string>& axis_names,
                                           std::map<std::string, ExperimentConfig::AxisInfo>& axis_info);
// How many stages a strategy drives on a device of `stages` stages: its own setting,
// resolved against the device.
void resolve_driven_stages(StrategySpec& st, int stages);

}  // namespace poltrack
