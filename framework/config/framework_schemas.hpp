// The framework's own option schemas (not a plugin's): the experiment's top level and
// clock, the device, its stages and spread, the polarimeter, the calibration, the
// stopping rule, the limits and the render section. Each options struct describes its
// keys beside itself (their units, ranges and meanings, in its `describe`): the loader
// validates by it, the normalized configuration is written by it, and `poltrack list`
// prints it.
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
  template <class S>
  static void describe(S& s) {
    s.text("experiment", &TopOptions::experiment, "name; outputs go to results/<name>/")
        .text("description", &TopOptions::description, "free text, copied to the manifest")
        .integer("seed", &TopOptions::seed, "", "master seed of all random streams", between(0, 9.007199254740991e15))
        .integer("trials", &TopOptions::trials, "count", "Monte Carlo trials per strategy and sweep point",
                 between(1, 1e9))
        .text("baseline", &TopOptions::baseline,
              "label of the strategy paired comparisons refer to (default: the first)")
        .integer("hold_intervals", &TopOptions::hold_intervals, "count",
                 "sub-intervals of each period the continuous-time (time_) metrics integrate over; even, 0 = none",
                 between(0, 64))
        .require("experiment");
  }
};

// The clock: how many periods a trial runs, and how long a period is.
struct ClockOptions {
  std::int64_t periods = 1000;
  double period = 1e-6;
  template <class S>
  static void describe(S& s) {
    s.integer("periods", &ClockOptions::periods, "periods", "loop periods per trial", between(1, 1e8))
        .number("period", &ClockOptions::period, "s", "loop period T", Range{0.0, 1.0, true, false})
        .plausible("period", 1e-9, 1e-3, "us");
  }
};

const Schema<TopOptions>& top_schema();
const Schema<ClockOptions>& clock_schema();
const Schema<StopRule>& stop_schema();
const Schema<RunLimits>& limits_schema();
const Schema<StageParams>& stage_schema();
const Schema<PolarimeterOptions>& polarimeter_schema();
const Schema<CalibrationOptions>& calibration_schema();
const Schema<DeviceOptions>& device_schema();
const Schema<StageSpread>& spread_schema();

// Every key the top level of an experiment file may hold.
std::vector<std::string> top_level_keys();

}  // namespace poltrack
