// Per-trial metrics: their names, units and definitions, in one table that the
// CSV writers, the statistics and the documentation all read.
//
// Errors are those of the true output SOP against the target: through each hold
// (the time_ metrics) and at each reading instant, before the strategy reacts
// (docs/design.md §4). Means and maxima are exact;
// percentiles are read from the recorder's fine log histogram (64 bins per octave,
// about 1.1% wide), interpolated geometrically within their bin and clamped to the
// observed extremes. A metric with no data in a trial (e.g. no recovery happened) is NaN.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "framework/format/names.hpp"

namespace poltrack {

enum class Metric : std::size_t {
  // Continuous time: the error through each hold, the interval a setting holds
  // (loop/hold_error.hpp); NaN when the experiment's hold_intervals is 0.
  time_chord_mean,
  time_chord_p50,
  time_chord_p90,
  time_chord_p99,
  time_chord_max,
  time_track_chord_mean,
  time_track_chord_p50,
  time_track_chord_p90,
  time_track_chord_p99,
  time_track_chord_max,
  time_penalty_db_mean,
  time_frac1,  // of time with chord above the first and second RecoveryThresholds
  time_frac2,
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
  // Recovery to the first and second of the RecoveryThresholds; their names carry
  // the thresholds (recover_0p1_mean with the default 0.1).
  recover1_mean,
  recover1_max,
  recover1_never,
  recover2_mean,
  recover2_max,
  recover2_never,
  // COCO's expected running time (docs/design.md §11) is a ratio of sums over trials:
  // the periods spent, recovered or not, over the events recovered.
  recover1_spent,
  recover2_spent,
  // Recovery from transients the drift reports (Drift::transient_began), to the same thresholds.
  transients,
  transient1_mean,
  transient1_never,
  transient1_spent,
  transient2_mean,
  transient2_never,
  transient2_spent,
  rotation_periods,
  sgd_periods,
  probe_periods,
  hold_periods,
  calibration_periods,
  v_min,
  v_max,
  clipped_periods,
  jump_periods,
  lost_readings,
  count_
};
inline constexpr std::size_t kMetricCount = static_cast<std::size_t>(Metric::count_);

struct MetricInfo {
  std::string name;
  std::string unit;
  std::string definition;
};

// The two chord thresholds recovery after a target change is timed to (an
// experiment's `recovery` key); each in (0, 2], the two different.
struct RecoveryThresholds {
  std::array<double, 2> chord{0.1, 0.01};
  bool operator==(const RecoveryThresholds&) const = default;
};

// Names, units and definitions of every metric, for one pair of recovery thresholds.
class MetricTable {
 public:
  explicit MetricTable(const RecoveryThresholds& t = {});
  const MetricInfo& operator[](Metric m) const { return info_[static_cast<std::size_t>(m)]; }
  // The metric called `name`, if any.
  std::optional<Metric> find(std::string_view name) const;
  std::vector<std::string> names() const;
  const RecoveryThresholds& thresholds() const { return thresholds_; }

 private:
  RecoveryThresholds thresholds_;
  std::array<MetricInfo, kMetricCount> info_;
};

// With the default thresholds (0.1, 0.01).
const MetricInfo& metric_info(Metric m);

struct TrialMetrics {
  std::array<double, kMetricCount> values{};
  double& operator[](Metric m) { return values[static_cast<std::size_t>(m)]; }
  double operator[](Metric m) const { return values[static_cast<std::size_t>(m)]; }
};

}  // namespace poltrack
