// The per-trial properties of the device's stages, declared and set side by side so a
// name cannot differ between the declaration (manifest, columns) and the value: the
// true parameters a trial draws (<field>_s<k>, role device), and a measuring
// calibration's errors against them (error_rms, <field>_err_s<k>, role calibration).
#pragma once

#include <vector>

#include "framework/hardware/device_model.hpp"
#include "framework/loop/properties.hpp"

namespace poltrack {

// The true parameters of each stage, when a trial draws its own (empty when not).
std::vector<PropertyInfo> drawn_stage_properties(const DeviceOptions& d);
void report_drawn_stages(const std::vector<StageParams>& drawn, TrialProperties& out);

// The errors of a measuring calibration's estimates against the true parameters at
// the end of the last fit.
std::vector<PropertyInfo> calibration_error_properties(std::size_t stages);
void report_calibration_errors(const std::vector<StageParams>& estimated, const std::vector<StageParams>& truth,
                               TrialProperties& out);

}  // namespace poltrack
