// How numbers are spelled inside the names poltrack gives columns, properties,
// histogram kinds and files.
#pragma once

#include <string>

namespace poltrack {

// A threshold as metric names and file names spell it: 0.1 -> "0p1", 1e-05 -> "1em05".
std::string threshold_tag(double t);

}  // namespace poltrack
