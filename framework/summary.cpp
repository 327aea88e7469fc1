#include "summary.hpp"

namespace poltrack {

std::vector<SummaryRow> summarize(const ExperimentConfig& cfg, const std::vector<TrialResult>& results) {
  std::vector<SummaryRow> rows;
  std::vector<std::vector<std::size_t>> index(cfg.variants.size());
  std::vector<double> seconds;
  for (std::size_t v = 0; v < cfg.variants.size(); ++v)
    for (std::size_t s = 0; s < cfg.variants[v].strategies.size(); ++s) {
      index[v].push_back(rows.size());
      SummaryRow r;
      r.variant = static_cast<std::int32_t>(v);
      r.strategy = static_cast<std::int32_t>(s);
      r.oracle = cfg.variants[v].strategies[s].built.oracle;
      rows.push_back(r);
      seconds.push_back(0.0);
    }
  for (const TrialResult& t : results) {
    const std::size_t i = index[static_cast<std::size_t>(t.key.variant)][static_cast<std::size_t>(t.key.strategy)];
    SummaryRow& r = rows[i];
    ++r.trials;
    r.oracle = r.oracle || t.oracle_used;
    for (std::size_t m = 0; m < kMetricCount; ++m) r.metrics[m].add(t.metrics.values[m]);
    seconds[i] += t.seconds;
  }
  for (std::size_t i = 0; i < rows.size(); ++i)
    rows[i].periods_per_s = seconds[i] > 0.0
                                ? static_cast<double>(rows[i].trials * cfg.clock.periods) / seconds[i]
                                : 0.0;
  return rows;
}

}  // namespace poltrack
