#include "plants/sop_playback.hpp"

#include <algorithm>
#include <cmath>

#include "plants/sop_speed.hpp"

namespace poltrack {

namespace {
// A unit vector perpendicular to a (for the great circle through antipodes).
Stokes perpendicular(const Stokes& a) {
  const Stokes helper = std::abs(a.x()) < 0.9 ? Stokes::UnitX() : Stokes::UnitY();
  return a.cross(helper).normalized();
}
}  // namespace

SopTrack::SopTrack(SopSeries series) : series_(std::move(series)) {
  const std::size_t n = series_.t.size();
  const double span = series_.t[n - 1] - series_.t[0];
  // The loop's closing segment (last -> first) lasts the mean sample interval.
  period_ = span + span / static_cast<double>(n - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const Stokes& a = series_.s[i];
    const Stokes& b = series_.s[(i + 1) % n];
    const double omega = SopSpeed::angle_between(a, b);
    omega_.push_back(omega);
    const double sine = std::sin(omega);
    // Near 0 the interpolation is linear then renormalized; near pi the circle
    // through a and b is undefined: one through a perpendicular direction is taken.
    inv_sin_.push_back(sine > 1e-6 ? 1.0 / sine : 0.0);
    normal_.push_back(perpendicular(a));
  }
}

double SopTrack::start(std::size_t i) const {
  return i + 1 < series_.t.size() ? series_.t[i] - series_.t[0] : series_.t.back() - series_.t[0];
}

double SopTrack::length(std::size_t i) const {
  return i + 1 < series_.t.size() ? series_.t[i + 1] - series_.t[i] : period_ - (series_.t.back() - series_.t[0]);
}

Stokes SopTrack::at(std::size_t i, double f) const {
  const std::size_t n = series_.t.size();
  const Stokes& a = series_.s[i];
  const Stokes& b = series_.s[(i + 1) % n];
  const double omega = omega_[i];
  if (inv_sin_[i] > 0.0)
    return ((std::sin((1.0 - f) * omega) * a + std::sin(f * omega) * b) * inv_sin_[i]).normalized();
  if (omega < 1.0) return ((1.0 - f) * a + f * b).normalized();
  // Antipodal: half a turn about normal_, a at f = 0, -a at f = 1.
  const double angle = f * omega;
  return (std::cos(angle) * a + std::sin(angle) * normal_[i]).normalized();
}

SopPlayback::SopPlayback(std::shared_ptr<const SopTrack> track, const PlaybackOptions& o, double random_offset)
    : track_(std::move(track)), o_(o), base_(o.offset + random_offset) {}

Stokes SopPlayback::at(double t) {
  const SopTrack& k = *track_;
  const std::size_t n = k.series().t.size();
  double u = base_ + o_.time_scale * t;
  if (o_.loop) {
    const double rounds = std::floor(u / k.duration());
    u -= rounds * k.duration();
    if (rounds != static_cast<double>(round_)) {  // a new round: from the first segment
      round_ = static_cast<std::int64_t>(rounds);
      cursor_ = 0;
    }
  } else if (u >= k.start(n - 1)) {
    ++held_;
    return k.series().s.back();
  }
  const std::size_t last = o_.loop ? n - 1 : n - 2;
  while (cursor_ < last && u >= k.start(cursor_) + k.length(cursor_)) ++cursor_;
  const double f = std::clamp((u - k.start(cursor_)) / k.length(cursor_), 0.0, 1.0);
  return k.at(cursor_, f);
}

}  // namespace poltrack
