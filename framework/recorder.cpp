#include "recorder.hpp"

#include <algorithm>
#include <limits>

namespace poltrack {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Type-7 percentile of sorted data.
double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return kNaN;
  const double h = p * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(h);
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

// Fills mean, p50, p90, p99, max for chord and the angle from it.
void describe(std::vector<double>& v, TrialMetrics& m, Metric chord_first, Metric angle_first) {
  std::sort(v.begin(), v.end());
  double sum = 0.0, angle_sum = 0.0;
  for (double c : v) {
    sum += c;
    angle_sum += angle_from_chord(c);
  }
  const double n = static_cast<double>(v.size());
  auto put = [&m](Metric first, int offset, double x) {
    m[static_cast<Metric>(static_cast<std::size_t>(first) + static_cast<std::size_t>(offset))] = x;
  };
  put(chord_first, 0, v.empty() ? kNaN : sum / n);
  put(angle_first, 0, v.empty() ? kNaN : angle_sum / n);
  const double ps[] = {0.5, 0.9, 0.99};
  for (int i = 0; i < 3; ++i) {
    put(chord_first, i + 1, percentile(v, ps[i]));
    // angle() is monotone, so the sorted chords are the sorted angles.
    if (v.empty()) {
      put(angle_first, i + 1, kNaN);
    } else {
      const double h = ps[i] * (n - 1.0);
      const auto lo = static_cast<std::size_t>(h);
      const std::size_t hi = std::min(lo + 1, v.size() - 1);
      const double a = angle_from_chord(v[lo]), b = angle_from_chord(v[hi]);
      put(angle_first, i + 1, a + (h - static_cast<double>(lo)) * (b - a));
    }
  }
  put(chord_first, 4, v.empty() ? kNaN : v.back());
  put(angle_first, 4, v.empty() ? kNaN : angle_from_chord(v.back()));
}

}  // namespace

void Recorder::Recovery::change(std::int64_t period) {
  close();
  since = period;
  done = false;
}

void Recorder::Recovery::observe(std::int64_t period, double chord) {
  if (since < 0 || done || !(chord < threshold)) return;
  const double periods = static_cast<double>(period - since);
  sum += periods;
  max = std::max(max, periods);
  ++count;
  done = true;
}

void Recorder::Recovery::close() {
  if (since >= 0 && !done) ++never;
  since = -1;
}

void Recorder::start(std::int64_t periods, bool trace) {
  const auto n = static_cast<std::size_t>(periods);
  chord_.clear();
  chord_.reserve(n);
  track_chord_.clear();
  track_chord_.reserve(n);
  tracing_ = trace;
  trace_.clear();
  penalty_sum_ = 0.0;
  above_0p1_ = changes_ = 0;
  for (auto& c : phase_count_) c = 0;
  v_min_ = HUGE_VAL;
  v_max_ = -HUGE_VAL;
  rec_0p1_ = Recovery{0.1};
  rec_0p01_ = Recovery{0.01};
  if (trace) trace_.reserve(n);
}

void Recorder::record(std::int64_t period, const PeriodRecord& r) {
  const double c = r.chord;
  chord_.push_back(c);
  if (r.target_moved) {
    ++changes_;
    rec_0p1_.change(period);
    rec_0p01_.change(period);
  } else {
    track_chord_.push_back(c);
  }
  rec_0p1_.observe(period, c);
  rec_0p01_.observe(period, c);
  penalty_sum_ += penalty_db_from_chord(c);
  if (c > 0.1) ++above_0p1_;
  ++phase_count_[static_cast<int>(r.phase)];
  for (int i = 0; i < r.applied->count; ++i) {
    v_min_ = std::min(v_min_, (*r.applied)[i]);
    v_max_ = std::max(v_max_, (*r.applied)[i]);
  }
  if (tracing_)
    trace_.push_back({period, *r.s_in, *r.s_out, *r.meas, *r.target, *r.applied, c, r.phase});
}

TrialMetrics Recorder::finish() {
  TrialMetrics m;
  const double n = static_cast<double>(chord_.size());
  describe(chord_, m, Metric::chord_mean, Metric::angle_mean);
  describe(track_chord_, m, Metric::track_chord_mean, Metric::track_angle_mean);
  m[Metric::penalty_db_mean] = n > 0 ? penalty_sum_ / n : kNaN;
  m[Metric::frac_chord_gt_0p1] = n > 0 ? static_cast<double>(above_0p1_) / n : kNaN;
  m[Metric::target_changes] = static_cast<double>(changes_);
  rec_0p1_.close();
  rec_0p01_.close();
  auto recovery = [&m](const Recovery& r, Metric mean, Metric max, Metric never) {
    m[mean] = r.count > 0 ? r.sum / static_cast<double>(r.count) : kNaN;
    m[max] = r.count > 0 ? r.max : kNaN;
    m[never] = static_cast<double>(r.never);
  };
  recovery(rec_0p1_, Metric::recover_0p1_mean, Metric::recover_0p1_max, Metric::recover_0p1_never);
  recovery(rec_0p01_, Metric::recover_0p01_mean, Metric::recover_0p01_max,
           Metric::recover_0p01_never);
  m[Metric::rotation_periods] = static_cast<double>(phase_count_[static_cast<int>(Phase::rotation)]);
  m[Metric::sgd_periods] = static_cast<double>(phase_count_[static_cast<int>(Phase::sgd)]);
  m[Metric::probe_periods] = static_cast<double>(phase_count_[static_cast<int>(Phase::probe)]);
  m[Metric::hold_periods] = static_cast<double>(phase_count_[static_cast<int>(Phase::hold)]);
  m[Metric::calibration_periods] =
      static_cast<double>(phase_count_[static_cast<int>(Phase::calibration)]);
  m[Metric::v_min] = n > 0 ? v_min_ : kNaN;
  m[Metric::v_max] = n > 0 ? v_max_ : kNaN;
  return m;
}

}  // namespace poltrack
