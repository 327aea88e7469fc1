#pragma once

#include "framework/config/registry.hpp"

namespace poltrack {
// The registry of every strategy and plant linked into the application.
Registry make_registry();
}  // namespace poltrack
