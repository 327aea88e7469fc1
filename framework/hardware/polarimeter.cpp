#include "framework/hardware/polarimeter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace poltrack {

std::string PolarimeterOptions::validate() const {
  // Beyond pi rad per axis a reading says nothing about the state (and noise * N(0,1)
  // could overflow).
  if (!(noise >= 0.0 && noise <= std::numbers::pi)) return "noise must be an angle in [0, pi] rad";
  if (!(window >= 0.0 && window <= 1.0)) return "window must be a share of the period in [0, 1]";
  if (loss_periods > 0 && loss_start < 1) return "a window of lost readings (loss_periods > 0) needs loss_start >= 1";
  return {};
}

Polarimeter::Polarimeter(PolarimeterOptions o) : opt_(o) {
  if (opt_.misalignment != 0.0)
    frame_ = Eigen::Quaterniond(Eigen::AngleAxisd(opt_.misalignment, opt_.misalignment_axis.normalized()));
  // Codes c * step, c = -(2^(b-1)) .. 2^(b-1) - 1: 0 is a code, the top one 1 - step.
  if (opt_.adc_bits > 0) adc_step_ = 2.0 / std::ldexp(1.0, static_cast<int>(opt_.adc_bits));
  delay_.assign(static_cast<std::size_t>(opt_.latency), Stokes(0.0, 0.0, 1.0));
  ideal_ = delay_.empty() && opt_.misalignment == 0.0 && opt_.noise == 0.0 && opt_.dop == 1.0 && adc_step_ == 0.0 &&
           !(opt_.loss > 0.0) && !(opt_.loss_periods > 0);
}

void Polarimeter::start(const Stokes& s_out) {
  for (Stokes& s : delay_) s = s_out;
  head_ = 0;
}

bool Polarimeter::measure_flawed(std::int64_t k, const Stokes& s_out, RandomStream& rng, Stokes& out) {
  Stokes described = s_out;
  if (!delay_.empty()) {  // the ring holds outputs k-L .. k-1; the oldest is read, s_out stored
    described = delay_[head_];
    delay_[head_] = s_out;
    head_ = head_ + 1 == delay_.size() ? 0 : head_ + 1;
  }
  out = read(described, rng);
  bool lost = opt_.loss_periods > 0 && k >= opt_.loss_start && k - opt_.loss_start < opt_.loss_periods;
  if (opt_.loss > 0.0) lost = (rng.uniform() < opt_.loss) || lost;  // drawn every period: the order is fixed
  if (lost) out = Stokes::Zero();
  return !lost;
}

Stokes Polarimeter::read(const Stokes& s_true, RandomStream& rng) const {
  Stokes s = opt_.misalignment != 0.0 ? Stokes(frame_ * s_true) : s_true;
  // The mean over a window is shorter than a unit vector: its length is kept and its
  // direction moved (a zero mean has none to move).
  double length = 1.0;
  if (opt_.window > 0.0) {
    length = s.norm();
    if (length > 0.0) s /= length;
  }
  if (opt_.noise != 0.0 && length > 0.0) {
    // An orthonormal tangent basis (u, w) at s, built from the axis least aligned with s.
    const Eigen::Vector3d a = std::abs(s.x()) < 0.6   ? Eigen::Vector3d::UnitX()
                              : std::abs(s.y()) < 0.6 ? Eigen::Vector3d::UnitY()
                                                      : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d u = s.cross(a).normalized();
    const Eigen::Vector3d w = s.cross(u);
    const double gu = rng.normal();  // two statements: the order of the draws is fixed
    const double gw = rng.normal();
    const Eigen::Vector3d n = opt_.noise * (gu * u + gw * w);
    const double len = n.norm();
    // Exponential map: move |n| rad along the great circle toward n.
    if (len != 0.0) s = std::cos(len) * s + (std::sin(len) / len) * n;
  }
  if (length != 1.0) s *= length;
  if (opt_.dop != 1.0) s *= opt_.dop;
  if (adc_step_ > 0.0)
    for (int i = 0; i < 3; ++i)
      s[i] = adc_step_ * std::clamp(std::nearbyint(s[i] / adc_step_), -1.0 / adc_step_, 1.0 / adc_step_ - 1.0);
  return s;
}

}  // namespace poltrack
