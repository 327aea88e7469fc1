// The 95% interval of a mean that figures draw: a bootstrap of the per-trial values,
// bias-corrected and accelerated (BCa). Every resampled mean lies between the smallest and the largest value, so the
// interval stays inside the metric's range (a chord in [0, 2], a fraction in [0, 1], a
// time >= 0), which a Student-t interval of few or skewed values does not: two trials'
// recovery times gave one from -398 to +466 periods. Too few values for an interval
// give none, and the figure marks the point with its n instead.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace poltrack::render {

inline constexpr std::size_t kMinValuesForInterval = 10;
inline constexpr int kBootstrapResamples = 1000;

struct MeanInterval {
  double lo = std::numeric_limits<double>::quiet_NaN(), hi = std::numeric_limits<double>::quiet_NaN();
  std::size_t n = 0;  // values
  bool defined() const { return std::isfinite(lo) && std::isfinite(hi); }
};

// Deterministic for a given `seed`: resamples drawn with splitmix64, the BCa levels'
// quantiles interpolated between order statistics (type 7). Fewer than kMinValuesForInterval
// finite values: no interval (lo and hi NaN).
MeanInterval bootstrap_mean_interval(const std::vector<double>& values, std::uint64_t seed, double level = 0.95,
                                     int resamples = kBootstrapResamples);

}  // namespace poltrack::render
