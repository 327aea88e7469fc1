// How numbers are spelled inside the names poltrack gives columns, properties,
// histogram kinds and files.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace poltrack {

// A threshold as metric names and file names spell it: 0.1 -> "0p1", 1e-05 -> "1em05".
std::string threshold_tag(double t);

// A per-stage name, the stage counted from 1: stage_name("v_pi", 1) -> "v_pi_s1".
std::string stage_name(std::string_view name, std::size_t stage);

// A strategy swept over its own parameters: the axis of parameter `param` is
// "BASE.param", and each combination's label is "BASE[param=value]..." in the order
// of its parameters: strategy_axis("hybrid", "eps") -> "hybrid.eps",
// swept_label("hybrid", {{"eps", "0.05"}}) -> "hybrid[eps=0.05]".
std::string strategy_axis(std::string_view base, std::string_view param);
std::string swept_label(std::string_view base, const std::vector<std::pair<std::string, std::string>>& param_values);

}  // namespace poltrack
