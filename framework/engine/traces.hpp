// Per-period traces of chosen trials: the CSV text of one trial's trace and where
// it goes in a results folder (traces/<point>-<variant>/<label>/trial_<k>.csv).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "framework/config/config.hpp"
#include "framework/engine/runner.hpp"
#include "framework/loop/recorder.hpp"

namespace poltrack {

// Writes the CSV text of a trace; `oracle`: the trial's strategy read true state
// (a column of every row).
void write_trace_csv(std::ostream& out, const std::vector<TraceRow>& trace, double period_s, bool oracle);
// The folder of a sweep point's traces (format/file_names.hpp): "2-random_walk-linewidth=100Hz".
std::string point_folder(const ExperimentConfig& cfg, std::int32_t point);
// The relative path of a trial's trace within the results folder:
// traces/<point_folder>/<file_safe(label)>/trial_<k>.csv.
std::string trace_path(const ExperimentConfig& cfg, const TrialKey& key);

}  // namespace poltrack
