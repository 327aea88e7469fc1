// The sweep points of one variant: every combination of its scenario and clock axes,
// counted (and refused when too many) before any is built.
#pragma once

#include <string>
#include <vector>

#include "framework/config/config.hpp"
#include "framework/config/reading/scenario.hpp"

namespace poltrack {

void build_points(const std::string& variant, const std::string& description, const Entries& top, const Mark& top_mark,
                  const RawScenario& raw, const Mark& scen_mark, const Where& scen_where,
                  const std::vector<StrategySpec>& strategies, const Registry& reg, ExperimentConfig& cfg);

}  // namespace poltrack
