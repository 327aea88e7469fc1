// The sweep points of one variant: every combination of its scenario and clock axes,
// counted (and refused when too many) before any is built.
#pragma once

#include <string>
#include <vector>

#include "framework/config/config.hpp"
#include "framework/config/reading/scenario.hpp"

namespace poltrack {

// One variant as its points are read: the experiment's top-level keys (its clock), its
// scenario (overlaid on the base) and its strategies.
struct VariantInput {
  std::string name, description;
  const Entries* top = nullptr;
  Mark top_mark;
  RawScenario scenario;
  Mark scenario_mark;
  Where scenario_where;
  std::vector<StrategySpec> strategies;
};

void build_points(const VariantInput& variant, const Registry& reg, ExperimentConfig& cfg);

}  // namespace poltrack
