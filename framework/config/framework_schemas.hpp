// The framework's own option schemas (not a plugin's): the experiment's top level and
// clock, the device, its stages and spread, the polarimeter, the calibration, the
// stopping rule, the limits and the render section. Each is the one list of its
// section's keys with their units, ranges and meanings: the loader validates by it,
// the normalized configuration is written by it, and `poltrack list` prints it.
#pragma once

#include <string>
#include <vector>

#include "framework/config/config.hpp"
#include "framework/config/schema.hpp"

namespace poltrack {

// The top level's own scalar keys.
struct TopOptions {
  std::string experiment;
  std::string description;
  std::int64_t seed = 1;
  std::int64_t trials = 100;
  std::string baseline;
  std::int64_t hold_intervals = 8;
  std::string validate() const {
    if (hold_intervals % 2 != 0) return "hold_intervals must be even (0 = no continuous-time metrics)";
    if (experiment.empty()) return "experiment name must not be empty";
    if (experiment.size() > 100) return "experiment name is longer than 100 characters";
    if (experiment.find_first_not_of('.') == std::string::npos) return "experiment name must not be only dots";
    for (char c : experiment)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
        return "experiment name may only hold letters, digits, '_', '-' and '.'";
    return {};
  }
};

// The clock: how many periods a trial runs, and how long a period is.
struct ClockOptions {
  std::int64_t periods = 1000;
  double period = 1e-6;
};

const Schema<TopOptions>& top_schema();
const Schema<ClockOptions>& clock_schema();
const Schema<StopRule>& stop_schema();
const Schema<RunLimits>& limits_schema();
const Schema<StageParams>& stage_schema();
const Schema<PolarimeterOptions>& polarimeter_schema();
const Schema<CalibrationOptions>& calibration_schema();
// The device section's own scalar keys (its lists, stages and initial, are read by
// hand; `model` names the device model, whose parameters are the section's other keys).
const Schema<DeviceOptions>& device_schema();
const Schema<StageSpread>& spread_schema();

// Every key the top level of an experiment file may hold.
std::vector<std::string> top_level_keys();

}  // namespace poltrack
