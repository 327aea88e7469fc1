// Runs trials of an experiment. A trial is named by its key (variant, strategy,
// trial index); its result depends only on that key and the configuration, as
// every random stream is keyed by (seed, variant, trial, purpose) — the strategy
// is not in the key, so all strategies of a variant see the same drift, targets,
// noise and calibration (common random numbers).
//
// run_trial() is reentrant: trials may run in any order on any thread.
#pragma once

#include <cstdint>
#include <vector>

#include "config.hpp"
#include "metrics.hpp"
#include "recorder.hpp"

namespace poltrack {

struct TrialKey {
  std::int32_t variant = 0;
  std::int32_t strategy = 0;
  std::int64_t trial = 0;
};

struct TrialResult {
  TrialKey key;
  TrialMetrics metrics;
  bool oracle_used = false;               // the strategy read true state
  std::vector<StageParams> estimated;     // the strategy's calibrated parameters
  std::vector<TraceRow> trace;            // when the trial is traced
  double seconds = 0.0;                   // wall time of the closed loop
};

// The work list of a whole experiment, in a fixed order.
std::vector<TrialKey> all_trials(const ExperimentConfig& cfg);

TrialResult run_trial(const ExperimentConfig& cfg, const TrialKey& key);

// The estimated device of a trial: true parameters plus calibration error.
std::vector<StageParams> calibrated_stages(const ExperimentConfig& cfg, const TrialKey& key);

}  // namespace poltrack
