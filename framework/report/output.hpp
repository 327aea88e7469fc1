// Exports a run's outputs from the results store (docs/design.md §7): summary.csv,
// comparison.csv, trials.csv, recovery.csv, transient_recovery.csv, ert.csv and manifest.json (traces are written by
// the engine as trials finish, engine/traces.hpp). Every file is streamed to a temporary name and renamed into place,
// so a reader never sees a half-written file and a failed export leaves the previous file intact.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "framework/config/config.hpp"
#include "framework/engine/atomic_file.hpp"
#include "framework/engine/executor.hpp"
#include "framework/engine/montecarlo.hpp"
#include "framework/engine/runner.hpp"
#include "framework/engine/store.hpp"
#include "framework/engine/traces.hpp"
#include "framework/report/summary.hpp"

namespace poltrack {

struct RunInfo {
  std::string command_line;
  std::string start_utc, end_utc;
  double wall_seconds = 0.0;
  int threads = 0;
  Shard shard;             // the share of the work list the run had
  ExecutorInfo execution;  // processes, threads of each, hosts
  // For `poltrack merge`: the shards' folders, by shard index.
  std::vector<std::pair<std::string, Shard>> merged_from;
};

struct ExportResult {
  std::vector<PointSummary> points;
  std::vector<std::string> files;  // relative paths written or kept
};

ExportResult export_results(const std::filesystem::path& dir, const ExperimentConfig& cfg, const ResultStore& store,
                            const RunInfo& info, const RunReport& report);

// The human-readable table of one sweep point, as the CLI prints it.
std::string summary_table(const ExperimentConfig& cfg, const PointSummary& ps, std::int32_t point);

// One line per sweep point on how the stopping rule ended (converged or capped,
// the widest half-width and whose); "" without a rule.
std::string stop_report(const ExperimentConfig& cfg, const RunReport& report);

// The compiler that built the program ("g++ 12.2.0").
std::string compiler_name();

// "2026-12-14T01:02:03Z"
std::string utc_now();

}  // namespace poltrack
