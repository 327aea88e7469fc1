// What a run will cost, estimated from counts alone before anything is allocated
// or written, and refused (exit 2) when it exceeds the configuration's limits
// (`limits:`, config.hpp): a run is never let loose to die of std::bad_alloc or a
// full disk half-way. The estimates are upper bounds of the dominant terms:
//   memory  per trial in the work list and the store's index (~100 B), per
//           (point, strategy) the merged histograms, and per trace held at once
//           (at most 4 per thread in flight) sizeof(TraceRow) per period;
//   disk    per stored trial its row (8 B per metric, the estimated parameters and
//           properties, ~1.5x for SQLite's pages and index), per traced trial
//           ~300 B per period of CSV.
#pragma once

#include <filesystem>

#include "framework/config/config.hpp"
#include "framework/engine/runner.hpp"

namespace poltrack {

struct RunCost {
  double trials = 0;         // trials the run may compute (max_trials under a stopping rule)
  double periods = 0;        // loop periods over all those trials
  double traced_trials = 0;  // trials whose per-period traces are written
  double memory = 0;         // bytes, peak
  double disk = 0;           // bytes: store and traces
};

RunCost estimate_cost(const ExperimentConfig& cfg, int threads, const Shard& shard = {});

// The limits in bytes: the configuration's, or the machine's defaults (half the
// physical memory; the free space where `dir` is or would be created).
struct ByteLimits {
  double memory = 0, disk = 0;
  bool memory_default = true, disk_default = true;
  std::filesystem::path dir;     // the results folder
  std::filesystem::path volume;  // the folder (it or its nearest existing parent) whose free space was read
};
ByteLimits byte_limits(const RunLimits& limits, const std::filesystem::path& dir);

// Throws Error (failed_precondition) naming the configuration file, what was
// estimated and the limit, when the cost exceeds a limit.
void check_cost(const ExperimentConfig& cfg, const RunCost& cost, const ByteLimits& limits);

}  // namespace poltrack
