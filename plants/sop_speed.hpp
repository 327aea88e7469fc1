// The SOP speed a drift plant produced in its trial (docs/design.md §9): the angle
// on the sphere between the input SOPs of successive control instants, over the
// loop period, in rad/s — reported as its mean (the path length over the trial's
// duration), its rms (which weighs jumps and diffusive motion more) and its maximum
// over the trial's periods (the first period counts the move from the SOP at t = 0). Every
// drift plant keeps one and reports it, so every result shows what was faced.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "framework/core/stokes.hpp"
#include "framework/loop/properties.hpp"

namespace poltrack {

class SopSpeed {
 public:
  explicit SopSpeed(double period_s) : per_second_(1.0 / period_s) {}

  // Counts the move from `from` to `to` (unit SOPs) as one period's; returns its angle.
  double add(const Stokes& from, const Stokes& to) {
    const double angle = angle_between(from, to);
    sum_ += angle;
    sum_squares_ += angle * angle;
    max_ = std::max(max_, angle);
    ++periods_;
    return angle;
  }
  // A period without a move: what add(s, s) counts (its angle is exactly 0).
  void add_still() { ++periods_; }
  void report(TrialProperties& out) const {
    const double rms = periods_ > 0 ? std::sqrt(sum_squares_ / static_cast<double>(periods_)) * per_second_
                                    : std::numeric_limits<double>::quiet_NaN();
    out.set("mean_speed", periods_ > 0 ? sum_ / static_cast<double>(periods_) * per_second_
                                       : std::numeric_limits<double>::quiet_NaN());
    out.set("rms_speed", rms);
    out.set("max_speed", periods_ > 0 ? max_ * per_second_ : std::numeric_limits<double>::quiet_NaN());
  }

  // The angle between unit vectors, rad: from the chord c by the series of
  // 2 asin(c/2) where it is short (the common case; relative error below 1e-11,
  // and no trigonometry), else atan2(|a x b|, a.b), exact near 0 and near pi.
  static double angle_between(const Stokes& a, const Stokes& b) {
    const double c = (a - b).norm();
    if (c < 0.05) {
      const double c2 = c * c;
      return c * (1.0 + c2 * (1.0 / 24.0 + c2 * (3.0 / 640.0)));
    }
    return std::atan2(a.cross(b).norm(), a.dot(b));
  }

  // What report() sets, for a plant's registration.
  static std::vector<PropertyInfo> properties() {
    return {{"mean_speed", "rad/s", "the input SOP's path length on the sphere over the trial's duration"},
            {"rms_speed", "rad/s", "rms over the trial's periods of the input SOP's angular move per period over T"},
            {"max_speed", "rad/s", "largest angular move of the input SOP in one period, over T"}};
  }

 private:
  double per_second_;
  double sum_ = 0.0;
  double sum_squares_ = 0.0;
  double max_ = 0.0;
  long long periods_ = 0;
};

}  // namespace poltrack
