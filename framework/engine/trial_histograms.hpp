// The histograms of a trial, or of a (point, strategy) merged over its trials, by
// name: what the store's histograms table holds a row of each, under its kind.
#pragma once

#include <array>
#include <string>

#include "framework/loop/metrics.hpp"
#include "framework/stats/histogram.hpp"
#include "framework/stats/recovery_histogram.hpp"

namespace poltrack {

struct TrialHistograms {
  ErrorHistogram chord;  // the chord error of every period
  ErrorHistogram track;  // the chord error of the tracking periods
  // Recovery times to the first and second recovery threshold, after target changes
  // and after transients of the drift.
  std::array<RecoveryHistogram, 2> after_change, after_transient;

  RecoveryHistogram& recovery(RecoveryEvent event, int threshold) {
    return (event == RecoveryEvent::transient ? after_transient : after_change)[static_cast<std::size_t>(threshold)];
  }
  const RecoveryHistogram& recovery(RecoveryEvent event, int threshold) const {
    return (event == RecoveryEvent::transient ? after_transient : after_change)[static_cast<std::size_t>(threshold)];
  }

  // f(kind, histogram) for each histogram, kind its index in histogram_kinds().
  template <class F>
  void visit(F&& f) {
    each(*this, f);
  }
  template <class F>
  void visit(F&& f) const {
    each(*this, f);
  }

  void merge(const TrialHistograms& o) {
    chord.merge(o.chord);
    track.merge(o.track);
    for (std::size_t i = 0; i < 2; ++i) {
      after_change[i].merge(o.after_change[i]);
      after_transient[i].merge(o.after_transient[i]);
    }
  }
  bool operator==(const TrialHistograms&) const = default;

 private:
  template <class Self, class F>
  static void each(Self& self, F& f) {
    f(std::size_t{0}, self.chord);
    f(std::size_t{1}, self.track);
    for (std::size_t i = 0; i < 2; ++i) f(2 + i, self.after_change[i]);
    for (std::size_t i = 0; i < 2; ++i) f(4 + i, self.after_transient[i]);
  }
};

// The histograms' kinds, as the store names them, in visiting order: chord,
// track_chord, then recover_<tag> and transient_<tag> for each threshold (tag:
// threshold_tag).
using HistogramKinds = std::array<std::string, 6>;
inline HistogramKinds histogram_kinds(const RecoveryThresholds& t) {
  const std::string first = threshold_tag(t.chord[0]), second = threshold_tag(t.chord[1]);
  return {"chord", "track_chord", "recover_" + first, "recover_" + second, "transient_" + first, "transient_" + second};
}

}  // namespace poltrack
