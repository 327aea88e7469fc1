// Per-trial metrics: their names, units and definitions, in one table that the
// CSV writers, the statistics and the documentation all read.
//
// Errors are those of the true output SOP against the target at each period,
// before the strategy reacts (docs/design.md §4). Means and maxima are exact;
// percentiles are read from the recorder's fine log histogram (64 bins per octave,
// about 1.1% wide), interpolated geometrically within their bin and clamped to the
// observed extremes. A metric with no data in a trial (e.g. no recovery happened) is NaN.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

namespace poltrack {

enum class Metric : std::size_t {
  chord_mean,
  chord_p50,
  chord_p90,
  chord_p99,
  chord_max,
  angle_mean,
  angle_p50,
  angle_p90,
  angle_p99,
  angle_max,
  track_chord_mean,
  track_chord_p50,
  track_chord_p90,
  track_chord_p99,
  track_chord_max,
  track_angle_mean,
  track_angle_p50,
  track_angle_p90,
  track_angle_p99,
  track_angle_max,
  penalty_db_mean,
  frac_chord_gt_0p1,
  target_changes,
  recover_0p1_mean,
  recover_0p1_max,
  recover_0p1_never,
  recover_0p01_mean,
  recover_0p01_max,
  recover_0p01_never,
  rotation_periods,
  sgd_periods,
  probe_periods,
  hold_periods,
  calibration_periods,
  v_min,
  v_max,
  count_
};
inline constexpr std::size_t kMetricCount = static_cast<std::size_t>(Metric::count_);

struct MetricInfo {
  std::string_view name;
  std::string_view unit;
  std::string_view definition;
};

const MetricInfo& metric_info(Metric m);

struct TrialMetrics {
  std::array<double, kMetricCount> values{};
  double& operator[](Metric m) { return values[static_cast<std::size_t>(m)]; }
  double operator[](Metric m) const { return values[static_cast<std::size_t>(m)]; }
};

}  // namespace poltrack
