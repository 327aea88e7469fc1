// The unit of every option the registry and the framework's sections know, keyed as
// the report's conditions look them up (render/report.hpp): a plugin's options as
// "drift[scrambler].rate", the framework's by their path in a point of a manifest's
// configuration ("scenario.polarimeter.noise", "period_s").
#pragma once

#include "framework/config/registry.hpp"
#include "render/report.hpp"

namespace poltrack {

render::OptionUnits option_units(const Registry& registry);

}  // namespace poltrack
