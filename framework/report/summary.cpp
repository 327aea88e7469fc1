#include "framework/report/summary.hpp"

#include <algorithm>
#include <map>

#include "framework/engine/runner.hpp"
#include "framework/stats/wilcoxon.hpp"

namespace poltrack {

double SummaryRow::periods_per_s(const ExperimentConfig& cfg) const {
  const auto& pt = cfg.point(point);
  return seconds > 0 ? static_cast<double>(trials * pt.clock.periods) / seconds : 0.0;
}

std::int32_t baseline_of(const ExperimentConfig& cfg, std::int32_t point) {
  const auto& st = cfg.point(point).strategies;
  for (std::size_t s = 0; s < st.size(); ++s)
    if (st[s].label == cfg.baseline) return static_cast<std::int32_t>(s);
  return 0;
}

PointSummarizer::PointSummarizer(const ExperimentConfig& cfg, const ResultStore& store, std::int32_t point,
                                 std::size_t comparison_bytes)
    : cfg_(cfg), store_(store), point_(point), comparison_bytes_(comparison_bytes) {
  const SweepPoint& pt = cfg.point(point);
  for (std::size_t s = 0; s < pt.strategies.size(); ++s) {
    SummaryRow r;
    r.point = point;
    r.strategy = static_cast<std::int32_t>(s);
    r.oracle = pt.strategies[s].built.oracle;
    r.chord = store.histogram(point, r.strategy, false);
    r.track = store.histogram(point, r.strategy, true);
    out_.rows.push_back(r);
  }
  censored_by_.resize(pt.strategies.size());
  censored_.resize(pt.strategies.size());
  for (std::size_t s = 0; s < pt.strategies.size(); ++s)
    for (const PropertyColumn& c : property_columns(cfg, point, static_cast<std::int32_t>(s)))
      if (!c.info.censored_by.empty())
        censored_by_[s][c.column] = c.column.substr(0, c.column.size() - c.info.name.size()) + c.info.censored_by;
}

void PointSummarizer::add(const StoredTrial& t) {
  const auto s = static_cast<std::size_t>(t.key.strategy);
  SummaryRow& r = out_.rows[s];
  ++r.trials;
  r.oracle = r.oracle || t.oracle_used;
  r.seconds += t.seconds;
  for (std::size_t m = 0; m < kMetricCount; ++m) r.metrics[m].add(t.metrics.values[m]);
  for (const auto& [column, value] : t.properties) {
    const auto by = censored_by_[s].find(column);
    if (by == censored_by_[s].end()) {
      r.properties[column].add(value);
      continue;
    }
    bool lower_bound = false;
    for (const auto& [other, flag] : t.properties) lower_bound = lower_bound || (other == by->second && flag == 1.0);
    censored_[s][column].emplace_back(value, lower_bound);
  }
}

// The comparisons of every non-baseline strategy with the baseline on the metrics of
// `group`: differences over the trials both hold, in trial order, where both are finite.
void PointSummarizer::compare(const std::vector<Metric>& group, std::vector<ComparisonRow>& out) const {
  const std::size_t k = group.size(), strategies = out_.rows.size();
  std::vector<std::vector<std::int64_t>> trial(strategies);
  std::vector<std::vector<double>> values(strategies);  // trial-major, k a trial
  store_.for_each_metrics(point_, group, [&](const TrialKey& key, const double* v) {
    const auto s = static_cast<std::size_t>(key.strategy);
    trial[s].push_back(key.trial);
    values[s].insert(values[s].end(), v, v + k);
  });
  const auto b = static_cast<std::size_t>(baseline_of(cfg_, point_));
  std::vector<double> d;
  for (std::size_t s = 0; s < strategies; ++s) {
    if (s == b) continue;
    for (std::size_t g = 0; g < k; ++g) {
      ComparisonRow& c = out[s * kMetricCount + static_cast<std::size_t>(group[g])];
      c.point = point_;
      c.strategy = static_cast<std::int32_t>(s);
      c.baseline = static_cast<std::int32_t>(b);
      c.metric = group[g];
      d.clear();
      for (std::size_t i = 0, j = 0; i < trial[s].size(); ++i) {
        while (j < trial[b].size() && trial[b][j] < trial[s][i]) ++j;
        if (j == trial[b].size() || trial[b][j] != trial[s][i]) continue;
        const double x = values[s][i * k + g], y = values[b][j * k + g];
        if (!std::isfinite(x) || !std::isfinite(y)) continue;
        d.push_back(x - y);
        c.diff.add(x - y);
      }
      c.wilcoxon_p = wilcoxon_signed_rank(d).p;
    }
  }
}

PointSummary PointSummarizer::finish() {
  for (std::size_t s = 0; s < out_.rows.size(); ++s)
    for (auto& [column, values] : censored_[s]) out_.rows[s].censored[column] = kaplan_meier_median(std::move(values));
  for (SummaryRow& r : out_.rows) {
    const double mine = r.metric(Metric::chord_mean).mean();
    r.rank = 1;
    for (const SummaryRow& o : out_.rows)
      if (o.metric(Metric::chord_mean).mean() < mine) ++r.rank;
  }
  if (out_.rows.size() > 1) {
    std::int64_t rows = 0;
    for (const SummaryRow& r : out_.rows) rows += r.trials;
    // As many metrics a read as fit in comparison_bytes_ (one at least).
    const std::size_t per_group = std::clamp<std::size_t>(
        comparison_bytes_ / (sizeof(double) * static_cast<std::size_t>(std::max<std::int64_t>(rows, 1))), 1,
        kMetricCount);
    std::vector<ComparisonRow> all(out_.rows.size() * kMetricCount);
    for (std::size_t first = 0; first < kMetricCount; first += per_group) {
      std::vector<Metric> group;
      for (std::size_t m = first; m < std::min(kMetricCount, first + per_group); ++m)
        group.push_back(static_cast<Metric>(m));
      compare(group, all);
    }
    const auto b = static_cast<std::size_t>(baseline_of(cfg_, point_));
    for (std::size_t i = 0; i < all.size(); ++i)
      if (i / kMetricCount != b) out_.comparisons.push_back(all[i]);
  }
  return std::move(out_);
}

}  // namespace poltrack
