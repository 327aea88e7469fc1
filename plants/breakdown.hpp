// When a tracker loses a moving SOP (docs/design.md §9, `scrambler`), judged on the
// error a receiver sees: the moving mean of the hold's time-averaged chord over a
// window of W periods. The loop locks at the first full window whose mean is below the
// threshold (so the initial acquisition is not a breakdown) and breaks at the first
// window after that whose mean is not. The breakdown speed is the SOP's own speed over
// that window — its path on the sphere over W T — the speed whose error the window
// averaged, whatever a plant's nominal rate and its precession make it; the failing
// window's middle period is kept too.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace poltrack {

// The most periods a window may hold: its rings are allocated per trial.
inline constexpr std::int64_t kMaxBreakdownWindow = 1000000;

class BreakdownDetector {
 public:
  BreakdownDetector(double chord, std::int64_t window)
      : chord_(chord), chords_(static_cast<std::size_t>(window), 0.0), angles_(chords_.size(), 0.0) {}

  // Period `period`'s time-averaged chord and the SOP's angular move in it, rad.
  void observe(std::int64_t period, double chord_error, double angle) {
    if (broke()) return;
    const double c = chord_error < 2.0 ? chord_error : 2.0;  // NaN counts as lost, the worst chord
    chord_sum_ += c - chords_[head_];
    angle_sum_ += angle - angles_[head_];
    chords_[head_] = c;
    angles_[head_] = angle;
    if (++head_ == chords_.size()) {
      head_ = 0;
      resum();  // no rounding carried past a window
      full_ = true;
    }
    if (!full_) return;
    const double w = static_cast<double>(chords_.size());
    const bool above = !(chord_sum_ < chord_ * w);
    if (locked_at_ == 0) {
      if (first_angle_ < 0.0) first_angle_ = angle_sum_ / w;
      if (!above) locked_at_ = period;
      return;
    }
    if (above) {
      broke_at_ = std::max<std::int64_t>(1, period - static_cast<std::int64_t>(chords_.size() - 1) / 2);
      broke_angle_ = angle_sum_ / w;
    }
    last_angle_ = angle_sum_ / w;
  }

  bool locked() const { return locked_at_ > 0; }
  std::int64_t locked_at() const { return locked_at_; }  // the first locked window's last period; 0: never
  bool broke() const { return broke_at_ > 0; }
  std::int64_t broke_at() const { return broke_at_; }  // the failing window's middle period; 0: none
  // The SOP's mean move per period, rad: over the failing window; without a breakdown
  // over the last window (locked: a lower bound) or the first (never locked); negative
  // before a window is full.
  double angle_per_period() const { return broke() ? broke_angle_ : locked() ? last_angle_ : first_angle_; }

 private:
  void resum() {
    chord_sum_ = 0.0;
    angle_sum_ = 0.0;
    for (std::size_t i = 0; i < chords_.size(); ++i) {
      chord_sum_ += chords_[i];
      angle_sum_ += angles_[i];
    }
  }
  double chord_;
  std::vector<double> chords_, angles_;  // the last W periods'
  std::size_t head_ = 0;
  double chord_sum_ = 0.0, angle_sum_ = 0.0;
  bool full_ = false;
  std::int64_t locked_at_ = 0, broke_at_ = 0;
  double first_angle_ = -1.0, last_angle_ = -1.0, broke_angle_ = -1.0;
};

}  // namespace poltrack
