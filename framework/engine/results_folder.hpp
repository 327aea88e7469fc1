// A run's results folder, held for the length of the run. Before anything is
// written it is created (with its missing parents), locked against a second
// poltrack run, cleared of the temporary files a killed run left, and checked to be
// poltrack's own: a new or empty folder, one holding a results store, or one that
// holds only files poltrack writes. --force removes exactly those files
// (is_results_file), never a user's own. If the run fails before anything is
// stored, the folders it created are removed again.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "framework/core/error.hpp"
#include "framework/format/results_layout.hpp"

namespace poltrack {

class ResultsFolder {
 public:
  // Throws Error (failed_precondition) naming the folder: it cannot be created,
  // another run holds it ("another poltrack run is using DIR (pid N)"), or it holds
  // files poltrack did not write and no store.
  explicit ResultsFolder(std::filesystem::path dir);
  ~ResultsFolder();
  ResultsFolder(const ResultsFolder&) = delete;
  ResultsFolder& operator=(const ResultsFolder&) = delete;

  const std::filesystem::path& path() const { return dir_; }
  // Deletes the store, the exports, the traces and the figures poltrack wrote there.
  void clear_results() const;

  static constexpr std::string_view kLockFile = layout::kLock;

 private:
  void lock();
  void unlock();
  void check_owner() const;
  void remove_temporaries() const;

  std::filesystem::path dir_;
  std::vector<std::filesystem::path> created_;  // folders made here, outermost first
  int lock_fd_ = -1;
};

// Whether `rel` (relative to a results folder; `folder`: it is one) names a file or
// folder poltrack writes there: the store (results.sqlite and its journals), the
// exports, the lock, traces/<point>/<label>/trial_<k>.csv,
// figures/<kind>-*.png|mp4, and temporary files (temp_file.hpp).
bool is_results_file(const std::filesystem::path& rel, bool folder);

}  // namespace poltrack
