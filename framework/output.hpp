// Writes a run's outputs (DESIGN.md §7): trials.csv, summary.csv, traces/ and
// manifest.json. Every file is written to a temporary name and renamed into
// place, so a reader never sees a half-written file and an interrupted write
// leaves the previous file intact.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "config.hpp"
#include "runner.hpp"
#include "summary.hpp"

namespace poltrack {

struct RunInfo {
  std::string command_line;
  std::string start_utc, end_utc;
  double wall_seconds = 0.0;
};

// Replaces `path` atomically with `content`; creates parent folders.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

std::string trials_csv(const ExperimentConfig& cfg, const std::vector<TrialResult>& results);
std::string summary_csv(const ExperimentConfig& cfg, const std::vector<SummaryRow>& rows);
std::string trace_csv(const std::vector<TraceRow>& trace, double period_s);
std::string manifest_json(const ExperimentConfig& cfg, const std::vector<SummaryRow>& rows,
                          const RunInfo& info, const std::vector<std::string>& files);
// The relative path of a trial's trace within the results folder.
std::string trace_path(const ExperimentConfig& cfg, const TrialKey& key);

// Writes everything into `dir` and returns the files written (relative paths).
std::vector<std::string> write_outputs(const std::filesystem::path& dir, const ExperimentConfig& cfg,
                                       const std::vector<TrialResult>& results,
                                       const std::vector<SummaryRow>& rows, const RunInfo& info);

// The human-readable table of one variant, as the CLI prints it.
std::string summary_table(const ExperimentConfig& cfg, const std::vector<SummaryRow>& rows,
                          std::int32_t variant);

// "2026-12-14T01:02:03Z"
std::string utc_now();

const char* git_revision();  // generated at build time

}  // namespace poltrack
