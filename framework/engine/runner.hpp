// Runs trials of an experiment. A trial is named by its key (sweep point,
// strategy, trial index); its result depends only on that key and the
// configuration, as every random stream is keyed by (seed, point, trial,
// purpose) — the strategy is not in the key, so all strategies at a point see
// the same drift, targets, noise and calibration (common random numbers).
//
// run_trial() is reentrant: trials may run in any order on any thread.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "framework/config/config.hpp"
#include "framework/engine/trial_factory.hpp"
#include "framework/engine/trial_histograms.hpp"
#include "framework/loop/metrics.hpp"
#include "framework/loop/recorder.hpp"

namespace poltrack {

struct TrialResult {
  TrialKey key;
  TrialMetrics metrics;
  bool oracle_used = false;            // the strategy read true state
  std::vector<StageParams> estimated;  // the strategy's calibrated parameters
  TrialHistograms histograms;
  std::vector<TraceRow> trace;  // when the trial is traced
  // The plugins' per-trial properties, by output column (`<role>_<name>`); declared
  // ones left unset are NaN.
  std::vector<std::pair<std::string, double>> properties;
  double seconds = 0.0;  // wall time of the closed loop

  // f(name, field) for every field, in the order the MPI archive sends them.
  template <class Self, class F>
  static void visit(Self& r, F&& f) {
    f("key", r.key);
    f("metrics", r.metrics.values);
    f("oracle_used", r.oracle_used);
    f("estimated", r.estimated);
    f("histograms", r.histograms);
    f("trace", r.trace);
    f("properties", r.properties);
    f("seconds", r.seconds);
  }
};

// A job-array shard (`poltrack run --shard I/N`): shard I of N (1-based) runs the
// trials whose index is I - 1 modulo N, at every point and for every strategy, so the
// N shards partition the work list and a strategy's trials stay paired within one.
struct Shard {
  std::int64_t index = 1, count = 1;
  bool whole() const { return count <= 1; }
  // The distance between the shard's trial indices (1 for the whole work list).
  std::int64_t stride() const { return whole() ? 1 : count; }
  bool holds(const TrialKey& k) const { return whole() || k.trial % count == index - 1; }
  // The first trial index at or after t that this shard holds (t >= 0).
  std::int64_t first_from(std::int64_t t) const {
    return whole() ? t : t + ((index - 1 - t % count) % count + count) % count;
  }
  bool operator==(const Shard&) const = default;
};
inline constexpr std::int64_t kMaxShards = 1000000;
// "I/N", 1 <= I <= N <= kMaxShards; anything else is bad input that names the text.
Shard parse_shard(const std::string& text);

// Calls f(key) for the trials [first, last) of every strategy at `point` that `shard`
// holds, trial by trial, strategies in order. Only the shard's keys are ever made, so
// a shard of a billion-trial run costs its own share (run_cost.hpp counts no more).
template <class F>
void for_each_trial(const ExperimentConfig& cfg, std::int32_t point, std::int64_t first, std::int64_t last,
                    const Shard& shard, F&& f) {
  const auto n = cfg.strategy_count(point);
  for (std::int64_t t = shard.first_from(first); t < last; t += shard.stride())
    for (std::int32_t s = 0; s < n; ++s) f(TrialKey{point, s, t});
}

// A trial's numbers must be finite to be stored (JSON and the exports have no inf):
// a non-finite estimated stage parameter is bad input naming the trial, the calibration
// and its options; an infinite metric (NaN is "undefined") an internal error. run_trial
// checks both, so such a trial ends the run with that message and is never stored.
void check_estimates(const ExperimentConfig& cfg, const TrialKey& key, const std::vector<StageParams>& estimated);
void check_metrics(const ExperimentConfig& cfg, const TrialKey& key, const TrialMetrics& metrics);

// `trace` asks for the per-period trace (otherwise none is kept).
TrialResult run_trial(const ExperimentConfig& cfg, const TrialKey& key, bool trace = false);

// A per-trial property as outputs name it.
struct PropertyColumn {
  std::string column;  // `<role>_<name>`, role strategy, drift or targets
  PropertyInfo info;
};
// Every property any plugin of the experiment declares, in a fixed order (points in
// order; drift, targets, then strategies), each column once.
std::vector<PropertyColumn> property_columns(const ExperimentConfig& cfg);
// The property columns of one (point, strategy).
std::vector<PropertyColumn> property_columns(const ExperimentConfig& cfg, std::int32_t point, std::int32_t strategy);

// Whether the configuration asks for this trial's trace.
bool traced(const ExperimentConfig& cfg, const TrialKey& key);

}  // namespace poltrack
