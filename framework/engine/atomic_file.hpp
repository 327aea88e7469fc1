// Files written under a temporary name and renamed into place, so a reader never
// sees a half-written file and a failed write leaves the previous file intact.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace poltrack {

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

}  // namespace poltrack
