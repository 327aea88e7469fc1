#include "framework/loop/recorder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace poltrack {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

void Recorder::Errors::add(double c, int bin, double angle) {
  ++hist.counts()[static_cast<std::size_t>(bin)];
  first = std::min(first, bin);
  last = std::max(last, bin);
  sum += c;
  angle_sum += angle;
  min = std::min(min, c);
  max = std::max(max, c);
  ++n;
}

void Recorder::Errors::chord_stats(double out[5]) const {
  const double ps[] = {0.5, 0.9, 0.99};
  double qs[3];
  hist.quantiles(ps, 3, qs, first, last, n);
  for (int i = 0; i < 5; ++i) {
    out[i] = kNaN;
    if (n > 0) out[i] = i == 0 ? sum / static_cast<double>(n) : i == 4 ? max : std::clamp(qs[i - 1], min, max);
  }
}

// Mean, p50, p90, p99 and max of chord, and the same of angle; angle is a
// monotone function of chord, so its percentiles are those of chord mapped.
void Recorder::Errors::describe(TrialMetrics& m, Metric chord_first, Metric angle_first) const {
  auto put = [&m](Metric first, int offset, double x) {
    m[static_cast<Metric>(static_cast<std::size_t>(first) + static_cast<std::size_t>(offset))] = x;
  };
  double c[5];
  chord_stats(c);
  for (int i = 0; i < 5; ++i) {
    put(chord_first, i, c[i]);
    put(angle_first, i, i == 0 ? (n > 0 ? angle_sum / static_cast<double>(n) : kNaN) : angle_from_chord(c[i]));
  }
}

void Recorder::Errors::reset() {
  if (first <= last) hist.clear(first, last);
  first = FineHistogram::kBins;
  last = -1;
  sum = angle_sum = 0.0;
  min = HUGE_VAL;
  max = -HUGE_VAL;
  n = 0;
}

void Recorder::HoldErrors::add(const HoldError& h, int bin) {
  mean.add(h.mean_chord, bin, 0.0);
  peak = std::max(peak, h.max_chord);
}

void Recorder::HoldErrors::reset() {
  mean.reset();
  peak = -HUGE_VAL;
}

void Recorder::HoldErrors::describe(TrialMetrics& m, Metric first) const {
  double c[5];
  mean.chord_stats(c);
  c[4] = mean.n > 0 ? peak : kNaN;
  for (std::size_t i = 0; i < 5; ++i) m[static_cast<Metric>(static_cast<std::size_t>(first) + i)] = c[i];
}

void Recorder::Recovery::reset() {
  since = -1;
  done = false;
  sum = max = 0.0;
  count = never = spent = 0;
  hist.counts().fill(0);
}

void Recorder::Recovery::change(std::int64_t period) {
  close(period - 1);
  since = period;
  done = false;
}

void Recorder::Recovery::observe(std::int64_t period, double chord) {
  if (since < 0 || done || !(chord < threshold)) return;
  const double periods = static_cast<double>(period - since);
  sum += periods;
  max = std::max(max, periods);
  ++count;
  spent +=
      std::max<std::int64_t>(period - since, 1);  // an event costs at least a period, as COCO charges one evaluation
  hist.add(period - since);
  done = true;
}

void Recorder::Recovery::close(std::int64_t last) {
  if (since >= 0 && !done) {
    ++never;
    spent += last + 1 - since;
    hist.add_never();
  }
  since = -1;
}

void Recorder::Transient::reset() {
  open = false;
  sum = 0.0;
  count = never = spent = 0;
  hist.counts().fill(0);
}

void Recorder::Transient::begin(std::int64_t period) {
  close(period - 1);
  open = true;
  peak = 0.0;
  first_above = returned = -1;
}

void Recorder::Transient::observe(std::int64_t period, double chord) {
  if (!open) return;
  const bool above = !(chord < threshold);  // NaN counts as disturbed
  if (above && first_above < 0) first_above = period;
  if (!(chord <= peak)) {
    peak = std::isnan(chord) ? 2.0 : chord;
    returned = -1;
  } else if (!above && returned < 0) {
    returned = period;
  }
}

void Recorder::Transient::close(std::int64_t last) {
  if (!open) return;
  open = false;
  if (first_above >= 0 && returned < 0) {
    ++never;
    spent += last + 1 - first_above;
    hist.add_never();
    return;
  }
  const std::int64_t periods = first_above < 0 ? 0 : returned - first_above;
  sum += static_cast<double>(periods);
  spent += std::max<std::int64_t>(periods, 1);
  ++count;
  hist.add(periods);
}

void Recorder::start(std::int64_t periods, bool trace, const RecoveryThresholds& recovery) {
  const auto n = static_cast<std::size_t>(periods);
  if (used_) {  // a fresh recorder is already zero: 42 kB less to clear per trial
    all_.reset();
    track_.reset();
    time_all_.reset();
    time_track_.reset();
    for (auto& r : rec_) r.reset();
    for (auto& r : tr_) r.reset();
  }
  for (std::size_t i = 0; i < rec_.size(); ++i) rec_[i].threshold = tr_[i].threshold = recovery.chord[i];
  transients_ = last_period_ = 0;
  used_ = true;
  tracing_ = trace;
  trace_.clear();
  penalty_sum_ = time_penalty_sum_ = 0.0;
  time_above_ = {};
  above_0p1_ = changes_ = clipped_ = jumps_ = lost_ = 0;
  for (auto& c : phase_count_) c = 0;
  v_min_ = HUGE_VAL;
  v_max_ = -HUGE_VAL;
  if (trace) trace_.reserve(n);
}

void Recorder::record(std::int64_t period, const PeriodRecord& r) {
  const double c = r.chord;
  const int bin = FineHistogram::bin(c);
  const double angle = angle_from_chord(c);
  all_.add(c, bin, angle);
  const double penalty = penalty_db_from_chord(c);
  if (r.hold) {
    // A still hold is its sample (hold_error.hpp): its bin and penalty are the sample's.
    const HoldError& h = *r.hold;
    const int hold_bin = h.still ? bin : FineHistogram::bin(h.mean_chord);
    time_all_.add(h, hold_bin);
    if (!r.target_moved && r.phase != Phase::calibration) time_track_.add(h, hold_bin);
    time_penalty_sum_ += h.still ? penalty : h.mean_power > 1e-16 ? -10.0 * std::log10(h.mean_power) : kMaxPenaltyDb;
    time_above_[0] += h.frac_above[0];
    time_above_[1] += h.frac_above[1];
  }
  if (r.target_moved) {
    ++changes_;
    rec_[0].change(period);
    rec_[1].change(period);
  } else if (r.phase != Phase::calibration) {
    track_.add(c, bin, angle);
  }
  // Recovery and transients are timed on what a receiver sees: the hold's average.
  const double seen = r.hold ? r.hold->mean_chord : c;
  rec_[0].observe(period, seen);
  rec_[1].observe(period, seen);
  if (r.transient) {
    ++transients_;
    tr_[0].begin(period);
    tr_[1].begin(period);
  }
  tr_[0].observe(period, seen);
  tr_[1].observe(period, seen);
  last_period_ = period;
  penalty_sum_ += penalty;
  if (c > 0.1) ++above_0p1_;
  clipped_ += r.clipped;
  jumps_ += r.jumped;
  lost_ += r.lost;
  ++phase_count_[static_cast<int>(r.phase)];
  for (int i = 0; i < r.applied->count; ++i) {
    v_min_ = std::min(v_min_, (*r.applied)[i]);
    v_max_ = std::max(v_max_, (*r.applied)[i]);
  }
  if (tracing_)
    trace_.push_back({period, *r.s_in, *r.s_out, *r.meas, *r.target, *r.applied, c, r.hold ? r.hold->mean_chord : kNaN,
                      r.hold ? r.hold->max_chord : kNaN, r.phase});
}

TrialMetrics Recorder::finish() {
  TrialMetrics m;
  const double n = static_cast<double>(all_.n);
  all_.describe(m, Metric::chord_mean, Metric::angle_mean);
  track_.describe(m, Metric::track_chord_mean, Metric::track_angle_mean);
  m[Metric::penalty_db_mean] = n > 0 ? penalty_sum_ / n : kNaN;
  time_all_.describe(m, Metric::time_chord_mean);
  time_track_.describe(m, Metric::time_track_chord_mean);
  const double holds = static_cast<double>(time_all_.mean.n);
  m[Metric::time_penalty_db_mean] = holds > 0 ? time_penalty_sum_ / holds : kNaN;
  m[Metric::time_frac1] = holds > 0 ? time_above_[0] / holds : kNaN;
  m[Metric::time_frac2] = holds > 0 ? time_above_[1] / holds : kNaN;
  m[Metric::frac_chord_gt_0p1] = n > 0 ? static_cast<double>(above_0p1_) / n : kNaN;
  m[Metric::target_changes] = static_cast<double>(changes_);
  for (auto& r : rec_) r.close(last_period_);
  for (auto& r : tr_) r.close(last_period_);
  auto recovery = [&m](const Recovery& r, Metric mean, Metric max, Metric never, Metric spent) {
    m[mean] = r.count > 0 ? r.sum / static_cast<double>(r.count) : kNaN;
    m[max] = r.count > 0 ? r.max : kNaN;
    m[never] = static_cast<double>(r.never);
    m[spent] = static_cast<double>(r.spent);
  };
  recovery(rec_[0], Metric::recover1_mean, Metric::recover1_max, Metric::recover1_never, Metric::recover1_spent);
  recovery(rec_[1], Metric::recover2_mean, Metric::recover2_max, Metric::recover2_never, Metric::recover2_spent);
  auto transient = [&m](const Transient& r, Metric mean, Metric never, Metric spent) {
    m[mean] = r.count > 0 ? r.sum / static_cast<double>(r.count) : kNaN;
    m[never] = static_cast<double>(r.never);
    m[spent] = static_cast<double>(r.spent);
  };
  m[Metric::transients] = static_cast<double>(transients_);
  transient(tr_[0], Metric::transient1_mean, Metric::transient1_never, Metric::transient1_spent);
  transient(tr_[1], Metric::transient2_mean, Metric::transient2_never, Metric::transient2_spent);
  m[Metric::rotation_periods] = static_cast<double>(phase_count_[static_cast<int>(Phase::rotation)]);
  m[Metric::sgd_periods] = static_cast<double>(phase_count_[static_cast<int>(Phase::sgd)]);
  m[Metric::probe_periods] = static_cast<double>(phase_count_[static_cast<int>(Phase::probe)]);
  m[Metric::hold_periods] = static_cast<double>(phase_count_[static_cast<int>(Phase::hold)]);
  m[Metric::calibration_periods] = static_cast<double>(phase_count_[static_cast<int>(Phase::calibration)]);
  m[Metric::v_min] = n > 0 ? v_min_ : kNaN;
  m[Metric::v_max] = n > 0 ? v_max_ : kNaN;
  m[Metric::clipped_periods] = static_cast<double>(clipped_);
  m[Metric::jump_periods] = static_cast<double>(jumps_);
  m[Metric::lost_readings] = static_cast<double>(lost_);
  return m;
}

}  // namespace poltrack
