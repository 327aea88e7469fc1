#include "framework/engine/results_folder.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <string_view>

#include "framework/core/temp_file.hpp"
#include "framework/core/utf8.hpp"
#include "framework/format/results_layout.hpp"

namespace poltrack {
namespace fs = std::filesystem;

namespace {

std::string shown(const fs::path& p) { return printable_utf8(p.string()); }

Error refused(const fs::path& dir, const std::string& why) {
  return Error(ErrorCategory::failed_precondition, fmt::format("{}: {}", shown(dir), why));
}

bool ends_with(std::string_view s, std::string_view tail) {
  return s.size() >= tail.size() && s.substr(s.size() - tail.size()) == tail;
}

bool is_trace_name(std::string_view f) {
  if (f.rfind("trial_", 0) != 0 || !ends_with(f, ".csv") || f.size() <= 10) return false;
  const std::string_view k = f.substr(6, f.size() - 10);
  return std::all_of(k.begin(), k.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool is_figure_name(std::string_view f) {
  const bool kind = std::any_of(layout::kFigureKinds.begin(), layout::kFigureKinds.end(),
                                [&](std::string_view k) { return f.rfind(k, 0) == 0; });
  const auto has = [&](std::string_view ext) {
    return f.size() > ext.size() + 1 && f[f.size() - ext.size() - 1] == '.' && ends_with(f, ext);
  };
  return kind && (has(layout::kAnimationFormat) ||
                  std::any_of(layout::kFigureFormats.begin(), layout::kFigureFormats.end(), has));
}

// Removes the empty folders below `top` (deepest first), then `top` if empty.
void remove_empty_folders(const fs::path& top) {
  std::error_code ec;
  if (!fs::is_directory(top, ec)) return;
  std::vector<fs::path> dirs;
  for (auto it = fs::recursive_directory_iterator(top, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec))
    if (it->is_directory(ec)) dirs.push_back(it->path());
  std::sort(dirs.begin(), dirs.end(), [](const fs::path& a, const fs::path& b) { return a.native() > b.native(); });
  for (const auto& d : dirs) fs::remove(d, ec);  // fails, harmlessly, unless empty
  fs::remove(top, ec);
}

}  // namespace

bool is_results_file(const fs::path& rel, bool folder) {
  std::vector<std::string> parts;
  for (const auto& p : rel) parts.push_back(p.string());
  if (parts.empty()) return false;
  // A temporary file or folder (render stages its figures in one), and all inside it.
  if (std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return is_temp_name(p); })) return true;
  const std::string& name = parts.back();
  const bool top = parts.size() == 1;
  if (top && folder) return name == layout::kTraces || name == layout::kFigures;
  if (top) return is_temp_name(name) || layout::is_top_file(name);
  if (parts.front() == layout::kTraces) {
    if (parts.size() <= 3) return folder;  // traces/<point>-<variant>/<label>/
    return parts.size() == 4 && !folder && (is_trace_name(name) || is_temp_name(name));
  }
  if (parts.front() == layout::kFigures)
    return parts.size() == 2 && !folder && (is_figure_name(name) || is_temp_name(name));
  return false;
}

ResultsFolder::ResultsFolder(fs::path dir) : dir_(std::move(dir)) {
  // The missing ancestors, so that a failure can take back exactly what was made.
  std::vector<fs::path> missing;
  std::error_code ec;
  for (fs::path p = fs::absolute(dir_, ec); !p.empty() && !fs::exists(fs::symlink_status(p, ec)); p = p.parent_path()) {
    missing.push_back(p);
    if (p == p.parent_path()) break;
  }
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    if (!fs::create_directory(*it, ec) && ec) {
      const std::string why = ec.message();
      for (const auto& c : created_) fs::remove(c, ec);
      throw refused(dir_, "cannot create the results folder: " + why);
    }
    created_.insert(created_.begin(), *it);
  }
  if (!fs::is_directory(dir_, ec)) throw refused(dir_, "is not a folder; give another results folder with --out");
  try {
    lock();
    remove_temporaries();
    check_owner();
  } catch (...) {
    unlock();
    for (const auto& c : created_) fs::remove(c, ec);  // only while empty
    throw;
  }
}

ResultsFolder::~ResultsFolder() {
  unlock();
  std::error_code ec;
  for (const auto& c : created_) fs::remove(c, ec);  // a folder this run made goes again while empty
}

void ResultsFolder::lock() {
  const fs::path file = dir_ / kLockFile;
  // flock is released by the kernel when the holder exits, however it ends. The
  // file is removed when the run ends, so a lock taken on a file another run had
  // just removed is retried on the file now in place.
  for (int attempt = 0; attempt < 100; ++attempt) {
    lock_fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (lock_fd_ < 0)
      throw refused(dir_, fmt::format("cannot create the lock file {}: {}", kLockFile, std::strerror(errno)));
    if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
      std::array<char, 32> buf{};
      const ssize_t n = ::pread(lock_fd_, buf.data(), buf.size() - 1, 0);
      // Not ours: closed at once, so that nothing on the way out (unlock) takes it for ours.
      ::close(lock_fd_);
      lock_fd_ = -1;
      std::string pid = n > 0 ? std::string(buf.data(), static_cast<std::size_t>(n)) : std::string();
      pid = pid.substr(0, pid.find_first_not_of("0123456789"));
      throw refused(dir_, fmt::format("another poltrack run is using this folder (pid {}); wait for it to finish or "
                                      "give another folder with --out",
                                      pid.empty() ? "unknown" : pid));
    }
    struct stat held {
    }, now{};
    if (::fstat(lock_fd_, &held) == 0 && ::stat(file.c_str(), &now) == 0 && held.st_ino == now.st_ino &&
        held.st_dev == now.st_dev) {
      const std::string pid = std::to_string(::getpid());
      if (::ftruncate(lock_fd_, 0) != 0 || ::pwrite(lock_fd_, pid.data(), pid.size(), 0) < 0) {
        // The lock holds without the pid: a second run then names none.
      }
      return;
    }
    ::close(lock_fd_);
    lock_fd_ = -1;
  }
  throw refused(dir_, "cannot take the lock file: it keeps being replaced");
}

// Only the holder gets here with a descriptor (lock() keeps none it failed to lock), so
// a refused command never removes the lock file of the run that holds the folder.
void ResultsFolder::unlock() {
  if (lock_fd_ < 0) return;
  std::error_code ec;
  fs::remove(dir_ / kLockFile, ec);  // while still held: no run can take a file about to go
  ::close(lock_fd_);
  lock_fd_ = -1;
}

void ResultsFolder::check_owner() const {
  std::error_code ec;
  if (fs::exists(dir_ / layout::kStore, ec)) return;  // a store: the store checks it is poltrack's
  std::vector<std::string> foreign;
  for (auto it = fs::recursive_directory_iterator(dir_, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const fs::path rel = it->path().lexically_relative(dir_);
    const bool folder = it->is_directory(ec) && !it->is_symlink(ec);
    if (is_results_file(rel, folder)) continue;
    foreign.push_back(shown(rel));
    if (folder) it.disable_recursion_pending();
    if (foreign.size() == 3) break;
  }
  if (ec) throw refused(dir_, "cannot list the results folder: " + ec.message());
  if (!foreign.empty())
    throw refused(dir_, fmt::format("holds files poltrack did not write ({}{}) and no results store; poltrack writes "
                                    "only into a new or empty folder or its own results folder: give another "
                                    "with --out",
                                    fmt::join(foreign, ", "), foreign.size() == 3 ? ", ..." : ""));
}

void ResultsFolder::remove_temporaries() const {
  std::error_code ec;
  std::vector<fs::path> stale;
  for (auto it = fs::recursive_directory_iterator(dir_, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (!is_temp_name(it->path().filename().string())) continue;
    stale.push_back(it->path());
    if (it->is_directory(ec)) it.disable_recursion_pending();
  }
  for (const auto& f : stale) fs::remove_all(f, ec);
}

void ResultsFolder::clear_results() const {
  std::error_code ec;
  std::vector<fs::path> files;
  for (auto it = fs::recursive_directory_iterator(dir_, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const fs::path rel = it->path().lexically_relative(dir_);
    const bool folder = it->is_directory(ec) && !it->is_symlink(ec);
    if (!is_results_file(rel, folder)) {
      if (folder) it.disable_recursion_pending();
      continue;
    }
    if (!folder && rel != fs::path(kLockFile)) files.push_back(it->path());
  }
  if (ec) throw refused(dir_, "cannot list the results folder: " + ec.message());
  for (const auto& f : files)
    if (!fs::remove(f, ec) && ec) throw refused(dir_, fmt::format("cannot remove {}: {}", shown(f), ec.message()));
  remove_empty_folders(dir_ / layout::kTraces);
  remove_empty_folders(dir_ / layout::kFigures);
}

}  // namespace poltrack
