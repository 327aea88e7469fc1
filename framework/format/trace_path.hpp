// Where a traced trial's per-period trace stands in a results folder:
// traces/<point folder>/<file_safe label>/trial_<k>.csv. The engine writes traces by
// trace_path(); render finds them in the manifest's list of files by parse_trace_path().
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace poltrack {

// `point_folder`: point_file_name()'s name of the trial's point; `label`: the strategy's
// label as the configuration spells it.
std::string trace_path(std::string_view point_folder, std::string_view label, std::int64_t trial);

// A trace's path relative to the results folder, in its parts.
struct TracePath {
  std::string point_folder, label;  // the label as file_safe spelled it
  std::int64_t trial = -1;
  // The point's index, from the folder's name ("2-random_walk-..." -> 2).
  std::int64_t point() const;
};
std::optional<TracePath> parse_trace_path(std::string_view relative);

}  // namespace poltrack
