// Reduces the stored trials of each sweep point to one row per strategy — for
// every metric the mean over trials, its standard deviation and 95% Student-t
// confidence interval (for a right-censored property its Kaplan-Meier median),
// plus pooled chord percentiles from the merged histograms —
// and to paired comparisons of each strategy with the baseline on the same
// trials: mean difference, its 95% CI and the Wilcoxon signed-rank p-value.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "framework/config/config.hpp"
#include "framework/engine/store.hpp"
#include "framework/stats/kaplan_meier.hpp"
#include "framework/stats/stats.hpp"

namespace poltrack {

struct SummaryRow {
  std::int32_t point = 0, strategy = 0;
  std::int64_t trials = 0;
  bool oracle = false;                               // declared by the strategy's options or observed in any trial
  std::array<RunningMoments, kMetricCount> metrics;  // by Metric
  const RunningMoments& metric(Metric m) const { return metrics[static_cast<std::size_t>(m)]; }
  std::map<std::string, RunningMoments> properties;  // by column (engine/runner.hpp)
  // Right-censored properties (PropertyInfo::censored_by), by column: never averaged.
  std::map<std::string, KaplanMeierMedian> censored;
  ErrorHistogram chord, track;  // merged over the point's trials
  double seconds = 0.0;         // closed-loop wall time summed over trials
  int rank = 0;                 // 1 = lowest mean chord_mean at the point (ties share a rank)
  double periods_per_s(const ExperimentConfig& cfg) const;
};

struct ComparisonRow {
  std::int32_t point = 0, strategy = 0, baseline = 0;
  Metric metric{};
  RunningMoments diff;  // strategy minus baseline, per trial
  double wilcoxon_p = 1.0;
};

struct PointSummary {
  std::vector<SummaryRow> rows;            // one per strategy
  std::vector<ComparisonRow> comparisons;  // per non-baseline strategy and metric
};

// The baseline's strategy index at a point.
std::int32_t baseline_of(const ExperimentConfig& cfg, std::int32_t point);

// Reduces one point's stored trials as they are read, one at a time in
// ResultStore::for_each_trial's order, so what it holds does not grow with the trial
// count (beyond the values of right-censored properties, 16 bytes a trial each). The
// paired comparisons need every trial's values at once: finish() reads them back
// from the store a group of metrics at a time, at most `comparison_bytes` of values
// per group (one metric at least).
inline constexpr std::size_t kComparisonBytes = std::size_t{32} << 20;

class PointSummarizer {
 public:
  PointSummarizer(const ExperimentConfig& cfg, const ResultStore& store, std::int32_t point,
                  std::size_t comparison_bytes = kComparisonBytes);
  void add(const StoredTrial& t);
  PointSummary finish();

 private:
  void compare(const std::vector<Metric>& group, std::vector<ComparisonRow>& out) const;

  const ExperimentConfig& cfg_;
  const ResultStore& store_;
  std::int32_t point_;
  std::size_t comparison_bytes_;
  PointSummary out_;
  // Per strategy: censored column -> its indicator column, and the (value, censored) pairs.
  std::vector<std::map<std::string, std::string>> censored_by_;
  std::vector<std::map<std::string, std::vector<std::pair<double, bool>>>> censored_;
};

// Pooled percentiles reported in summary.csv.
inline constexpr std::array<double, 4> kPooledPercentiles = {0.5, 0.9, 0.99, 0.999};

}  // namespace poltrack
