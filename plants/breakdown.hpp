// When a tracker loses a moving SOP (docs/design.md §9, `scrambler`): the first
// period from which the chord error stays above a threshold for K consecutive
// periods, counted only once the loop has first locked (chord below the threshold),
// so the initial acquisition is not taken for a breakdown.
#pragma once

#include <cstdint>

namespace poltrack {

class BreakdownDetector {
 public:
  BreakdownDetector(double chord, std::int64_t periods) : chord_(chord), periods_(periods) {}

  void observe(std::int64_t period, double chord_error) {
    if (broke()) return;
    const bool above = !(chord_error < chord_);  // NaN counts as lost
    if (locked_at_ == 0) {
      if (!above) locked_at_ = period;
      return;
    }
    if (!above) {
      run_ = 0;
      return;
    }
    if (run_++ == 0) run_start_ = period;
    if (run_ >= periods_) broke_at_ = run_start_;
  }

  bool locked() const { return locked_at_ > 0; }
  std::int64_t locked_at() const { return locked_at_; }  // 0: never
  bool broke() const { return broke_at_ > 0; }
  std::int64_t broke_at() const { return broke_at_; }  // the failing run's first period; 0: none

 private:
  double chord_;
  std::int64_t periods_;
  std::int64_t locked_at_ = 0, run_ = 0, run_start_ = 0, broke_at_ = 0;
};

}  // namespace poltrack
