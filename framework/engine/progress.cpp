#include "framework/engine/progress.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace poltrack {

void ProgressBar::add(std::int64_t done) {
  done_ += done;
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(200) && done_ < total_) return;
  last_ = now;
  draw();
}

void ProgressBar::draw() {
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = s > 0 ? static_cast<double>(done_) / s : 0.0;
  const double frac = total_ > 0 ? std::min(1.0, static_cast<double>(done_) / static_cast<double>(total_)) : 1.0;
  const int width = 30, filled = static_cast<int>(frac * width);
  const std::string eta = rate > 0 ? fmt::format("{:.0f} s", static_cast<double>(total_ - done_) / rate) : "-";
  out_ << fmt::format("\r[{}{}] {}/{} trials  {:.0f} trials/s  ETA {}   ", std::string(filled, '#'),
                      std::string(width - filled, '.'), done_, total_, rate, eta)
       << std::flush;
  drawn_ = true;
}

void ProgressBar::finish() {
  if (!drawn_) return;
  draw();
  out_ << "\n" << std::flush;
  drawn_ = false;
}

}  // namespace poltrack
