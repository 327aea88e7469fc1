// How numbers are spelled inside the names poltrack gives columns, properties,
// histogram kinds and files.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace poltrack {

// A threshold as metric names and file names spell it: 0.1 -> "0p1", 1e-05 -> "1em05".
std::string threshold_tag(double t);

// A per-stage name, the stage counted from 1: stage_name("v_pi", 1) -> "v_pi_s1".
std::string stage_name(std::string_view name, std::size_t stage);

}  // namespace poltrack
