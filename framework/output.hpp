// Exports a run's outputs from the results store (DESIGN.md §7): summary.csv,
// comparison.csv, trials.csv and manifest.json; traces are written as trials
// finish. Every file is streamed to a temporary name and renamed into place, so
// a reader never sees a half-written file and a failed export leaves the
// previous file intact.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "config.hpp"
#include "montecarlo.hpp"
#include "runner.hpp"
#include "store.hpp"
#include "summary.hpp"

namespace poltrack {

struct RunInfo {
  std::string command_line;
  std::string start_utc, end_utc;
  double wall_seconds = 0.0;
  int threads = 0;
};

// A file written under a temporary name and renamed into place by commit().
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  std::ostream& out() { return out_; }
  void commit();

 private:
  std::filesystem::path path_, tmp_;
  std::ofstream out_;
  bool done_ = false;
};

// Replaces `path` atomically with `content`; creates parent folders.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

// `oracle`: the trial's strategy read true state (a column of every row).
std::string trace_csv(const std::vector<TraceRow>& trace, double period_s, bool oracle);
// The relative path of a trial's trace within the results folder.
std::string trace_path(const ExperimentConfig& cfg, const TrialKey& key);

struct ExportResult {
  std::vector<PointSummary> points;
  std::vector<std::string> files;  // relative paths written or kept
};

ExportResult export_results(const std::filesystem::path& dir, const ExperimentConfig& cfg,
                            const ResultStore& store, const RunInfo& info, const RunReport& report);

// The human-readable table of one sweep point, as the CLI prints it.
std::string summary_table(const ExperimentConfig& cfg, const PointSummary& ps, std::int32_t point);

// "2026-12-14T01:02:03Z"
std::string utc_now();

const char* git_revision();  // generated at build time

}  // namespace poltrack
