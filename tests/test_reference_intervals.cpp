// Results may change in their last bits where an optimization changes rounding (a
// polynomial sine, a gain multiplied where it was divided, a reordered sum), but the
// reference scenario's statistics must not move: each of them, over the 200 trials of
// both variants of experiments/paper.yaml, stays inside the 95% interval that
// results/paper/summary.csv gave before any such change (commit 1396bd9, the results
// that reproduce the published 0.0813).
#include <gtest/gtest.h>

#include <cmath>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/engine/runner.hpp"

using namespace poltrack;

namespace {

struct Interval {
  const char* variant;
  Metric metric;
  double lo, hi;
};

// results/paper/summary.csv at 1396bd9: <metric>_ci95_lo and _ci95_hi.
const Interval kIntervals[] = {
    {"reproduction", Metric::chord_mean, 0.0805212771366594, 0.08199616073013362},
    {"reproduction", Metric::frac_chord_gt_0p1, 0.03819751974058663, 0.0391024802594134},
    {"reproduction", Metric::penalty_db_mean, 0.5004495969446572, 0.5285175555522978},
    {"reproduction", Metric::recover1_mean, 1.0038274504793763, 1.0154208522131314},
    {"reproduction", Metric::recover2_mean, 4.5364450191692605, 4.941656565323077},
    {"reproduction", Metric::track_chord_p99, 0.06503356212987847, 0.06912449556416132},
    {"honest", Metric::chord_mean, 0.12084936101685025, 0.12223660133782803},
    {"honest", Metric::frac_chord_gt_0p1, 0.14278772401569428, 0.15184227598430577},
    {"honest", Metric::penalty_db_mean, 0.4277187910322957, 0.4519501767121834},
    {"honest", Metric::recover1_mean, 1.0078003379349587, 1.0209059177719464},
    {"honest", Metric::recover2_mean, 9.012259088546546, 10.044937292780727},
    {"honest", Metric::track_chord_p99, 0.12554309326164026, 0.12776163076125657},
};

}  // namespace

TEST(ReferenceIntervals, StatisticsStayInsideTheCommittedIntervals) {
  const Registry reg = make_registry();
  const ExperimentConfig cfg = load_experiment(POLTRACK_SOURCE_DIR "/experiments/paper.yaml", reg);
  ASSERT_EQ(cfg.points.size(), 2u);
  for (std::int32_t p = 0; p < 2; ++p) {
    const std::string& variant = cfg.point(p).variant;
    std::vector<TrialMetrics> trials;
    for (std::int64_t t = 0; t < cfg.trials; ++t) trials.push_back(run_trial(cfg, TrialKey{p, 0, t}).metrics);
    int checked = 0;
    for (const Interval& iv : kIntervals) {
      if (variant != iv.variant) continue;
      double sum = 0.0;
      int n = 0;
      for (const TrialMetrics& m : trials)
        if (std::isfinite(m[iv.metric])) sum += m[iv.metric], ++n;
      ASSERT_GT(n, 0);
      const double mean = sum / n;
      EXPECT_GE(mean, iv.lo) << variant << " " << metric_info(iv.metric).name;
      EXPECT_LE(mean, iv.hi) << variant << " " << metric_info(iv.metric).name;
      ++checked;
    }
    EXPECT_EQ(checked, 6) << variant;
  }
}
