// Per-trial values of metrics from a results folder's trials.csv, by sweep point and
// strategy label: what a figure's interval of the mean (bootstrap.hpp) and its
// distributions are drawn from. Only the finite values are kept (a metric undefined
// in a trial, such as a recovery time without target changes, is "nan" there).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "framework/format/manifest.hpp"
#include "render/bootstrap.hpp"

namespace poltrack::render {

class TrialValues {
 public:
  // Reads the columns of `metrics` (each must be in the header). Throws
  // std::runtime_error "file:line: what" for a missing or malformed file.
  static TrialValues read(const std::filesystem::path& trials_csv, const std::vector<std::string>& metrics);

  // The finite values of `metric` over the trials of (point, label); empty when none.
  const std::vector<double>& of(std::int64_t point, const std::string& label, const std::string& metric) const;
  // Trials of (point, label) in the file, with the metric defined or not.
  std::size_t trials(std::int64_t point, const std::string& label) const;

 private:
  std::map<std::tuple<std::int64_t, std::string, std::string>, std::vector<double>> values_;
  std::map<std::pair<std::int64_t, std::string>, std::size_t> trials_;
};

// The per-trial values of those of `metrics` the folder's trials.csv has, `found[k]`
// telling whether metrics[k] is one; none when the manifest lists no trials.csv or it
// has none of them. Same errors as TrialValues::read.
std::optional<TrialValues> read_listed_trial_values(const std::filesystem::path& results_dir, const Manifest& manifest,
                                                    const std::vector<std::string>& metrics, std::vector<bool>& found);

// The 95% BCa bootstrap interval of the mean of (point, label)'s values of `metric`,
// seeded by the three: the same interval in every figure and in the report.
MeanInterval mean_interval_of(const TrialValues& values, std::int64_t point, const std::string& label,
                              const std::string& metric);

}  // namespace poltrack::render
