// Records one trial period by period and reduces it to TrialMetrics.
//
// Memory is flat in trial length: errors go into fixed-size histograms (means
// and maxima are exact; percentiles come from the fine histogram, within 1.1%).
// Only a traced trial keeps every period, reserved in start(), so recording a
// period never allocates.
// Not thread-safe: one recorder per trial.
#pragma once

#include <cstdint>
#include <vector>

#include "framework/core/stokes.hpp"
#include "framework/hardware/device.hpp"
#include "framework/loop/hold_error.hpp"
#include "framework/loop/metrics.hpp"
#include "framework/loop/port.hpp"
#include "framework/stats/histogram.hpp"
#include "framework/stats/recovery_histogram.hpp"

namespace poltrack {

struct TraceRow {
  std::int64_t period = 0;
  Stokes s_in, s_out, meas, target;
  Voltages applied;
  double chord = 0.0;
  double hold_chord = 0.0, hold_chord_max = 0.0;  // through the hold (NaN without the continuous metrics)
  Phase phase = Phase::hold;
};

struct PeriodRecord {
  const Stokes* s_in;
  const Stokes* s_out;
  const Stokes* meas;
  const Stokes* target;
  const Voltages* applied;
  double chord;
  const HoldError* hold;  // the error through the hold; null without the continuous metrics
  Phase phase;
  bool target_moved;  // the target changed at this period
  bool transient;     // the drift reported a transient beginning at this period
  bool clipped;       // a commanded voltage was beyond the device's limits
  bool jumped;        // the command jumped to an equivalent setting (Device::equivalent_jump)
  bool lost;          // the polarimeter gave no valid reading
};

class Recorder {
 public:
  void start(std::int64_t periods, bool trace, const RecoveryThresholds& recovery = {});
  void record(std::int64_t period, const PeriodRecord& r);
  TrialMetrics finish();

  const std::vector<TraceRow>& trace() const { return trace_; }
  // Chord histograms of all periods and of tracking periods, for pooling.
  ErrorHistogram chord_histogram() const { return all_.coarse(); }
  ErrorHistogram track_histogram() const { return track_.coarse(); }
  // Recovery times to chord < 0.1 and < 0.01 after each target change, complete after finish().
  // `i` 0 or 1: to the first or second threshold of start()'s RecoveryThresholds.
  const RecoveryHistogram& recovery(int i) const { return rec_[static_cast<std::size_t>(i)].hist; }
  // Recovery times after each transient (the transient metrics' definition), the same way.
  const RecoveryHistogram& transient_recovery(int i) const { return tr_[static_cast<std::size_t>(i)].hist; }

 private:
  struct Errors {
    FineHistogram hist;
    double sum = 0.0, angle_sum = 0.0, min = HUGE_VAL, max = -HUGE_VAL;
    std::int64_t n = 0;
    // The bins used (first > last: none): a trial's errors span a few octaves of the
    // histogram's 31, so clearing, percentiles and coarsening scan only these.
    int first = FineHistogram::kBins, last = -1;
    ErrorHistogram coarse() const { return last < first ? ErrorHistogram{} : coarsen(hist, first, last); }
    // chord with its fine-histogram bin and its angle, computed once per period
    // for both the all-periods and the tracking-periods set.
    void add(double chord, int bin, double angle);
    void reset();  // in place: no 16 kB temporaries per trial
    void describe(TrialMetrics& m, Metric chord_first, Metric angle_first) const;
    void chord_stats(double out[5]) const;  // mean, p50, p90, p99, max; NaN when empty
  };

  // The continuous-time errors of one set of holds: each hold's time-averaged chord
  // in `mean`, the largest instantaneous chord in `peak`.
  struct HoldErrors {
    Errors mean;
    double peak = -HUGE_VAL;
    void add(const HoldError& h, int bin);
    void reset();
    void describe(TrialMetrics& m, Metric first) const;  // mean, p50, p90, p99, max
  };

  struct Recovery {
    explicit Recovery(double t) : threshold(t) {}
    double threshold;
    std::int64_t since = -1;  // period of the open change, -1 when none open
    bool done = false;
    double sum = 0.0, max = 0.0;
    std::int64_t count = 0, never = 0, spent = 0;
    RecoveryHistogram hist;
    void reset();  // as constructed, threshold kept
    void change(std::int64_t period);
    void observe(std::int64_t period, double chord);
    void close(std::int64_t last);  // the last period of the open change's window
  };

  // Recovery from a transient: timed from the first disturbed period of its window
  // (chord >= threshold) to the first undisturbed one after the window's peak, so a
  // noise spike after the return does not decide it.
  struct Transient {
    explicit Transient(double t) : threshold(t) {}
    double threshold;
    bool open = false;
    double peak = 0.0;
    std::int64_t first_above = -1, returned = -1;  // -1: none yet
    double sum = 0.0;
    std::int64_t count = 0, never = 0, spent = 0;
    RecoveryHistogram hist;
    void reset();
    void begin(std::int64_t period);
    void observe(std::int64_t period, double chord);
    void close(std::int64_t last);
  };

  Errors all_, track_;
  HoldErrors time_all_, time_track_;
  double time_penalty_sum_ = 0.0;
  std::array<double, 2> time_above_{};
  std::vector<TraceRow> trace_;
  bool tracing_ = false;
  double penalty_sum_ = 0.0;
  std::int64_t above_0p1_ = 0, changes_ = 0, clipped_ = 0, jumps_ = 0, lost_ = 0;
  std::int64_t phase_count_[kPhaseCount] = {};
  double v_min_ = HUGE_VAL, v_max_ = -HUGE_VAL;
  std::array<Recovery, 2> rec_{Recovery{0.1}, Recovery{0.01}};
  std::array<Transient, 2> tr_{Transient{0.1}, Transient{0.01}};
  std::int64_t transients_ = 0, last_period_ = 0;
  bool used_ = false;  // start() ran before: the histograms need clearing
};

}  // namespace poltrack
