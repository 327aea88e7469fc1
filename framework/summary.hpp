// Reduces trial results to one row per (variant, strategy): for every metric the
// mean over trials with its standard deviation and 95% Student-t confidence
// interval, plus the closed loop's speed.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "config.hpp"
#include "runner.hpp"
#include "stats.hpp"

namespace poltrack {

struct SummaryRow {
  std::int32_t variant = 0, strategy = 0;
  std::int64_t trials = 0;
  bool oracle = false;  // declared by the strategy's options or observed in any trial
  std::array<RunningMoments, kMetricCount> metrics;
  double periods_per_s = 0.0;  // simulated periods per second of closed-loop wall time
};

std::vector<SummaryRow> summarize(const ExperimentConfig& cfg, const std::vector<TrialResult>& results);

}  // namespace poltrack
