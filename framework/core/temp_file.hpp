// The one naming rule for the temporary files poltrack writes before renaming them
// into place (exports, traces, figures): ".<name>.poltrack-tmp-<pid>-<n>" next to
// the target. A run that is killed leaves them behind; the next run on the folder
// recognizes them by this name and removes them (engine/results_folder.hpp).
#pragma once

#include <filesystem>
#include <string_view>

namespace poltrack {

// A fresh temporary path next to `target` (unique within the process).
std::filesystem::path temp_path_for(const std::filesystem::path& target);

// Whether a file name (no folder) is one temp_path_for makes.
bool is_temp_name(std::string_view filename);

}  // namespace poltrack
