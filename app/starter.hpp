// The commented starter experiment `poltrack init FILE` writes: every section of an
// experiment file with its options at their schemas' defaults (so it is derived, not
// a second copy of them), and a short comparison that `poltrack run` accepts as it is.
#pragma once

#include <string>

#include "framework/config/config.hpp"

namespace poltrack {

std::string starter_experiment(const Registry& registry);

}  // namespace poltrack
