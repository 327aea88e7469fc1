// A measured SOP series played back at the control instants (the `replay` drift and
// target schedule, docs/design.md §9): the file's time u = t_0 + offset + time_scale t,
// the SOP between two samples by spherical linear interpolation (slerp, constant
// angular speed along the great circle between them), and past the last sample
// either held there or, looping, carried back to the first over the mean sample
// interval and round again.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "framework/core/stokes.hpp"
#include "plants/sop_series.hpp"

namespace poltrack {

struct PlaybackOptions {
  double time_scale = 1.0;  // file seconds per simulated second
  double offset = 0.0;      // s of file time from its first sample
  bool loop = false;
};

// The series with what slerp needs per segment, shared by every trial of a configuration.
class SopTrack {
 public:
  explicit SopTrack(SopSeries series);
  const SopSeries& series() const { return series_; }
  double duration() const { return period_; }  // one round, s (with the loop's closing segment)
  std::size_t segments() const { return omega_.size(); }
  // The SOP on segment i (from sample i to i + 1, the last closing the loop) at fraction f.
  Stokes at(std::size_t i, double f) const;
  double start(std::size_t i) const;  // segment i's first time, s from t_0
  double length(std::size_t i) const;

 private:
  SopSeries series_;
  std::vector<double> omega_, inv_sin_;  // per segment: the angle, 1/sin(angle) (0: nlerp)
  std::vector<Stokes> normal_;           // for antipodal samples: the great circle's normal
  double period_ = 0.0;
};

// One trial's cursor on a track; advance(t) in non-decreasing t.
class SopPlayback {
 public:
  SopPlayback(std::shared_ptr<const SopTrack> track, const PlaybackOptions& o, double random_offset);
  Stokes at(double t);                         // t: simulated s from the trial's start
  std::int64_t held() const { return held_; }  // calls past the end without loop

 private:
  std::shared_ptr<const SopTrack> track_;
  PlaybackOptions o_;
  double base_;  // file time (from t_0) at t = 0
  std::size_t cursor_ = 0;
  std::int64_t round_ = 0;
  std::int64_t held_ = 0;
};

}  // namespace poltrack
