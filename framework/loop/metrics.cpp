#include "framework/loop/metrics.hpp"

#include <fmt/format.h>

namespace poltrack {
namespace {

// Recovery metrics are patterns: the tag and value of recovery threshold `threshold`
// (0 or 1; -1 for none) fill them in.
struct Pattern {
  const char* name;
  const char* unit;
  const char* definition;
  int threshold = -1;
};
constexpr std::array<Pattern, kMetricCount> kInfo = {{
    {"time_chord_mean", "1",
     "chord error |s_out(t) - target| averaged over time: over every hold (the interval from one reading to the next, "
     "through which a setting holds), by quadrature on the plant's path"},
    {"time_chord_p50", "1", "median over holds of each hold's time-averaged chord error"},
    {"time_chord_p90", "1", "90th percentile over holds of each hold's time-averaged chord error"},
    {"time_chord_p99", "1", "99th percentile over holds of each hold's time-averaged chord error"},
    {"time_chord_max", "1", "largest chord error at any instant of the quadrature over all holds"},
    {"time_track_chord_mean", "1",
     "chord error averaged over the time of tracking holds (all but each target change's own and the calibration's)"},
    {"time_track_chord_p50", "1", "median over tracking holds of each hold's time-averaged chord error"},
    {"time_track_chord_p90", "1", "90th percentile over tracking holds of each hold's time-averaged chord error"},
    {"time_track_chord_p99", "1", "99th percentile over tracking holds of each hold's time-averaged chord error"},
    {"time_track_chord_max", "1", "largest chord error at any instant of the quadrature over tracking holds"},
    {"time_penalty_db_mean", "dB",
     "mean over holds of -10 log10 of the power a polarizer aligned with the target passes, averaged over the hold "
     "(as an integrating detector sees it; capped at 160 dB)"},
    {"time_frac_chord_gt{}", "1", "fraction of time (over all holds) with chord error > {}", 0},
    {"time_frac_chord_gt{}", "1", "fraction of time (over all holds) with chord error > {}", 1},
    {"chord_mean", "1", "mean chord error |s_out - t| over all periods"},
    {"chord_p50", "1", "median chord error over all periods"},
    {"chord_p90", "1", "90th percentile of chord error over all periods"},
    {"chord_p99", "1", "99th percentile of chord error over all periods"},
    {"chord_max", "1", "largest chord error over all periods"},
    {"angle_mean", "rad", "mean angle error 2 asin(chord/2) over all periods"},
    {"angle_p50", "rad", "median angle error over all periods"},
    {"angle_p90", "rad", "90th percentile of angle error over all periods"},
    {"angle_p99", "rad", "99th percentile of angle error over all periods"},
    {"angle_max", "rad", "largest angle error over all periods"},
    {"track_chord_mean", "1",
     "mean chord error over tracking periods (all but each target change's own period and the calibration's periods)"},
    {"track_chord_p50", "1", "median chord error over tracking periods"},
    {"track_chord_p90", "1", "90th percentile of chord error over tracking periods"},
    {"track_chord_p99", "1", "99th percentile of chord error over tracking periods"},
    {"track_chord_max", "1", "largest chord error over tracking periods"},
    {"track_angle_mean", "rad", "mean angle error over tracking periods"},
    {"track_angle_p50", "rad", "median angle error over tracking periods"},
    {"track_angle_p90", "rad", "90th percentile of angle error over tracking periods"},
    {"track_angle_p99", "rad", "99th percentile of angle error over tracking periods"},
    {"track_angle_max", "rad", "largest angle error over tracking periods"},
    {"penalty_db_mean", "dB",
     "mean of -10 log10(1 - chord^2/4) over all periods: power lost behind a polarizer aligned with the target (capped "
     "at 160 dB)"},
    {"frac_chord_gt_0p1", "1", "fraction of all periods with chord error > 0.1"},
    {"target_changes", "count", "target changes that moved the target (period 1 counts)"},
    {"recover{}_mean", "periods",
     "mean over target changes of the periods from the change (period 0) to the first chord < {}; changes that never "
     "recovered excluded",
     0},
    {"recover{}_max", "periods", "largest recovery time to chord < {}", 0},
    {"recover{}_never", "count",
     "target changes with no period of chord < {} before the next change or the trial's end", 0},
    {"recover{}_mean", "periods",
     "mean over target changes of the periods from the change (period 0) to the first chord < {}; changes that never "
     "recovered excluded",
     1},
    {"recover{}_max", "periods", "largest recovery time to chord < {}", 1},
    {"recover{}_never", "count",
     "target changes with no period of chord < {} before the next change or the trial's end", 1},
    {"recover{}_spent", "periods",
     "periods spent on target changes until chord < {}: the recovery time of those that recovered (at least 1), the "
     "periods to the next change or past the trial's end of those that did not",
     0},
    {"recover{}_spent", "periods",
     "periods spent on target changes until chord < {}: the recovery time of those that recovered (at least 1), the "
     "periods to the next change or past the trial's end of those that did not",
     1},
    {"transients", "count", "transients the drift reported (a lightning strike's arrival)"},
    {"transient{}_mean", "periods",
     "mean over transients of the periods from the first chord >= {0} in the transient's window (its arrival to the "
     "next one or the trial's end) to the first chord < {0} after the window's peak, 0 when the chord stayed below; "
     "unrecovered transients excluded",
     0},
    {"transient{}_never", "count", "transients whose window ended with no chord < {} after its peak", 0},
    {"transient{}_spent", "periods",
     "periods spent on transients until chord < {}: the recovery time of those that recovered (at least 1), the "
     "periods from the first disturbed one past the window's end of those that did not",
     0},
    {"transient{}_mean", "periods",
     "mean over transients of the periods from the first chord >= {0} in the transient's window (its arrival to the "
     "next one or the trial's end) to the first chord < {0} after the window's peak, 0 when the chord stayed below; "
     "unrecovered transients excluded",
     1},
    {"transient{}_never", "count", "transients whose window ended with no chord < {} after its peak", 1},
    {"transient{}_spent", "periods",
     "periods spent on transients until chord < {}: the recovery time of those that recovered (at least 1), the "
     "periods from the first disturbed one past the window's end of those that did not",
     1},
    {"rotation_periods", "periods", "periods whose voltages were set by a rotation step"},
    {"sgd_periods", "periods", "periods whose voltages were set by a gradient (or optimizer) update"},
    {"probe_periods", "periods", "periods spent on probes (finite-difference or optimizer evaluations)"},
    {"hold_periods", "periods", "periods with voltages held (e.g. the initial voltages)"},
    {"calibration_periods", "periods", "periods spent calibrating the device"},
    {"v_min", "V", "lowest voltage the device received on any electrode"},
    {"v_max", "V", "highest voltage the device received on any electrode"},
    {"clipped_periods", "periods", "periods whose command had a voltage beyond the device's limits (+-v_limit)"},
    {"jump_periods", "periods",
     "periods whose command jumped to an equivalent setting: a stage's retardation moved by more than pi rad while its "
     "rotation moved by less than 0.5 rad"},
    {"lost_readings", "periods", "periods whose polarimeter reading was not valid (loss of light)"},
}};

}  // namespace

MetricTable::MetricTable(const RecoveryThresholds& t) : thresholds_(t) {
  for (std::size_t m = 0; m < kMetricCount; ++m) {
    const Pattern& p = kInfo[m];
    if (p.threshold >= 0) {
      const double th = t.chord[static_cast<std::size_t>(p.threshold)];
      info_[m] = {fmt::format(fmt::runtime(p.name), "_" + threshold_tag(th)), p.unit,
                  fmt::format(fmt::runtime(p.definition), th)};
    } else {
      info_[m] = {p.name, p.unit, p.definition};
    }
  }
}

std::optional<Metric> MetricTable::find(std::string_view name) const {
  for (std::size_t m = 0; m < kMetricCount; ++m)
    if (info_[m].name == name) return static_cast<Metric>(m);
  return std::nullopt;
}

std::vector<std::string> MetricTable::names() const {
  std::vector<std::string> out;
  for (const auto& i : info_) out.push_back(i.name);
  return out;
}

const MetricInfo& metric_info(Metric m) {
  static const MetricTable defaults;
  return defaults[m];
}

}  // namespace poltrack
