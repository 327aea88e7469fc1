#include "framework/report/summary.hpp"

#include <map>

#include "framework/engine/runner.hpp"
#include "framework/stats/wilcoxon.hpp"

namespace poltrack {

double SummaryRow::periods_per_s(const ExperimentConfig& cfg) const {
  const auto& pt = cfg.points[static_cast<std::size_t>(point)];
  return seconds > 0 ? static_cast<double>(trials * pt.clock.periods) / seconds : 0.0;
}

std::int32_t baseline_of(const ExperimentConfig& cfg, std::int32_t point) {
  const auto& st = cfg.points[static_cast<std::size_t>(point)].strategies;
  for (std::size_t s = 0; s < st.size(); ++s)
    if (st[s].label == cfg.baseline) return static_cast<std::int32_t>(s);
  return 0;
}

PointSummary summarize_point(const ExperimentConfig& cfg, const ResultStore& store, std::int32_t point,
                             const std::vector<StoredTrial>& trials) {
  const SweepPoint& pt = cfg.points[static_cast<std::size_t>(point)];
  PointSummary out;
  for (std::size_t s = 0; s < pt.strategies.size(); ++s) {
    SummaryRow r;
    r.point = point;
    r.strategy = static_cast<std::int32_t>(s);
    r.oracle = pt.strategies[s].built.oracle;
    r.chord = store.histogram(point, r.strategy, false);
    r.track = store.histogram(point, r.strategy, true);
    out.rows.push_back(r);
  }
  // Per strategy: trial index -> metrics, for pairing.
  std::vector<std::map<std::int64_t, const TrialMetrics*>> by_trial(pt.strategies.size());
  // Per strategy: censored column -> its indicator column, and the (value, censored) pairs.
  std::vector<std::map<std::string, std::string>> censored_by(pt.strategies.size());
  std::vector<std::map<std::string, std::vector<std::pair<double, bool>>>> censored(pt.strategies.size());
  for (std::size_t s = 0; s < pt.strategies.size(); ++s)
    for (const PropertyColumn& c : property_columns(cfg, point, static_cast<std::int32_t>(s)))
      if (!c.info.censored_by.empty())
        censored_by[s][c.column] = c.column.substr(0, c.column.size() - c.info.name.size()) + c.info.censored_by;
  for (const StoredTrial& t : trials) {
    const auto s = static_cast<std::size_t>(t.key.strategy);
    SummaryRow& r = out.rows[s];
    ++r.trials;
    r.oracle = r.oracle || t.oracle_used;
    r.seconds += t.seconds;
    for (std::size_t m = 0; m < kMetricCount; ++m) r.metrics[m].add(t.metrics.values[m]);
    for (const auto& [column, value] : t.properties) {
      const auto by = censored_by[s].find(column);
      if (by == censored_by[s].end()) {
        r.properties[column].add(value);
        continue;
      }
      bool lower_bound = false;
      for (const auto& [other, flag] : t.properties) lower_bound = lower_bound || (other == by->second && flag == 1.0);
      censored[s][column].emplace_back(value, lower_bound);
    }
    by_trial[s][t.key.trial] = &t.metrics;
  }
  for (std::size_t s = 0; s < pt.strategies.size(); ++s)
    for (auto& [column, values] : censored[s]) out.rows[s].censored[column] = kaplan_meier_median(std::move(values));
  for (SummaryRow& r : out.rows) {
    const double mine = r.metrics[static_cast<std::size_t>(Metric::chord_mean)].mean();
    r.rank = 1;
    for (const SummaryRow& o : out.rows)
      if (o.metrics[static_cast<std::size_t>(Metric::chord_mean)].mean() < mine) ++r.rank;
  }
  const std::int32_t b = baseline_of(cfg, point);
  for (std::size_t s = 0; s < pt.strategies.size(); ++s) {
    if (static_cast<std::int32_t>(s) == b) continue;
    for (std::size_t m = 0; m < kMetricCount; ++m) {
      ComparisonRow c;
      c.point = point;
      c.strategy = static_cast<std::int32_t>(s);
      c.baseline = b;
      c.metric = static_cast<Metric>(m);
      std::vector<double> d;
      for (const auto& [trial, metrics] : by_trial[s]) {
        auto it = by_trial[static_cast<std::size_t>(b)].find(trial);
        if (it == by_trial[static_cast<std::size_t>(b)].end()) continue;
        const double x = metrics->values[m] - it->second->values[m];
        if (!std::isfinite(metrics->values[m]) || !std::isfinite(it->second->values[m])) continue;
        d.push_back(x);
        c.diff.add(x);
      }
      c.wilcoxon_p = wilcoxon_signed_rank(d).p;
      out.comparisons.push_back(c);
    }
  }
  return out;
}

}  // namespace poltrack
