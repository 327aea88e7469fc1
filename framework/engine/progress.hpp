// A one-line progress bar on a terminal: trials done/total, trials/s, ETA.
// Silent when disabled (stderr not a terminal, or --quiet). Not thread-safe.
#pragma once

#include <chrono>
#include <cstdint>
#include <ostream>

namespace poltrack {

class ProgressBar {
 public:
  ProgressBar(std::ostream& out, bool enabled) : out_(out), enabled_(enabled) {}
  ~ProgressBar() { finish(); }
  void total(std::int64_t n) { total_ = n; }
  void add(std::int64_t done);  // `done` more trials finished
  void finish();

 private:
  void draw();
  std::ostream& out_;
  bool enabled_;
  bool drawn_ = false;
  std::int64_t total_ = 0, done_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_{};
};

}  // namespace poltrack
