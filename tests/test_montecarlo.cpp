#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <random>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/config/tree_json.hpp"
#include "framework/engine/montecarlo.hpp"
#include "framework/engine/store.hpp"
#include "framework/report/summary.hpp"
#include "framework/stats/stats.hpp"
#include "tests/test_support.hpp"

#include <sqlite3.h>

using namespace poltrack;

namespace {
const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

// Two strategies, noise on, a swept drift speed and a swept strategy parameter.
const char* kSweepConfig = R"(experiment: mc
seed: 11
trials: 12
periods: 300
scenario:
  drift: {plant: paper_arcs, speed: [3000, 30000]}
  targets: {plant: switching}
  polarimeter: {noise_deg: 0.25}
strategies:
  - {strategy: hybrid, gradient: oracle}
  - {strategy: hybrid, label: h, gradient: measured, eps: {from: 0.05, to: 0.2, steps: 2}}
)";

struct Collected {
  std::map<TrialKey, TrialResult> by_key;
};

Collected run_all(const ExperimentConfig& cfg, std::vector<TrialKey> keys, int threads) {
  Collected c;
  run_trials(
      cfg, keys, threads, [](const TrialKey&) { return false; },
      [&](TrialResult&& r) { c.by_key.emplace(r.key, std::move(r)); });
  return c;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
}  // namespace

TEST(Sweep, ScenarioAxesMakePointsAndStrategyAxesMakeStrategies) {
  const ExperimentConfig cfg = parse_experiment(kSweepConfig, "mc.yaml", registry());
  ASSERT_EQ(cfg.points.size(), 2u);
  EXPECT_EQ(cfg.axis_names, (std::vector<std::string>{"drift.speed", "h.eps"}));
  // Axis units come from the swept parameter's schema; a list is neither linear nor log.
  EXPECT_EQ(cfg.axis_info.at("drift.speed").unit, "rad/s");
  EXPECT_EQ(cfg.axis_info.at("drift.speed").scale, "list");
  EXPECT_EQ(cfg.axis_info.at("h.eps").scale, "linear");
  for (std::size_t p = 0; p < 2; ++p) {
    const SweepPoint& pt = cfg.points[p];
    ASSERT_EQ(pt.axes.size(), 1u);
    EXPECT_EQ(pt.axes[0].axis, "drift.speed");
    EXPECT_EQ(pt.axes[0].value, p == 0 ? "3000" : "30000");
    EXPECT_EQ(to_json(pt.scenario.drift.params)["speed"], p == 0 ? 3000.0 : 30000.0);
    ASSERT_EQ(pt.strategies.size(), 3u);
    EXPECT_EQ(pt.strategies[0].label, "hybrid[oracle]");
    EXPECT_EQ(pt.strategies[1].label, "h[eps=0.05]");
    EXPECT_EQ(pt.strategies[2].label, "h[eps=0.2]");
    EXPECT_EQ(to_json(pt.strategies[2].built.params)["eps"], 0.2);
    EXPECT_EQ(pt.strategies[1].axes[0].axis, "h.eps");
  }
}

TEST(Sweep, LogRangeIsGeometricWithExactEnds) {
  const std::string text = std::string(kSweepConfig)
                               .replace(std::string(kSweepConfig).find("[3000, 30000]"), 13,
                                        "{from: 1000, to: 100000, steps: 5, scale: log}");
  const ExperimentConfig cfg = parse_experiment(text, "mc.yaml", registry());
  ASSERT_EQ(cfg.points.size(), 5u);
  EXPECT_EQ(cfg.axis_info.at("drift.speed").scale, "log");
  std::vector<double> v;
  for (const auto& p : cfg.points) v.push_back(to_json(p.scenario.drift.params)["speed"].get<double>());
  EXPECT_EQ(v.front(), 1000.0);
  EXPECT_EQ(v.back(), 100000.0);
  for (std::size_t i = 1; i < v.size(); ++i) EXPECT_NEAR(v[i] / v[i - 1], std::sqrt(10.0), 1e-12);
}

TEST(MonteCarlo, PerTrialResultsAreBitwiseIndependentOfThreadsAndOrder) {
  const ExperimentConfig cfg = parse_experiment(kSweepConfig, "mc.yaml", registry());
  std::vector<TrialKey> keys;
  for (std::int32_t p = 0; p < 2; ++p)
    for_each_trial(cfg, p, 0, cfg.trials, Shard{}, [&](const TrialKey& k) { keys.push_back(k); });
  const Collected one = run_all(cfg, keys, 1);
  ASSERT_EQ(one.by_key.size(), keys.size());
  std::vector<TrialKey> shuffled = keys;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937_64(5));
  std::vector<TrialKey> reversed(keys.rbegin(), keys.rend());
  for (const auto& [threads, order] : {std::pair{2, &keys}, {7, &keys}, {2, &shuffled}, {7, &reversed}}) {
    const Collected other = run_all(cfg, *order, threads);
    ASSERT_EQ(other.by_key.size(), keys.size());
    for (const auto& [k, r] : one.by_key) {
      const TrialResult& o = other.by_key.at(k);
      for (std::size_t m = 0; m < kMetricCount; ++m)
        ASSERT_TRUE(same_bits(r.metrics.values[m], o.metrics.values[m]))
            << "threads " << threads << " point " << k.point << " strategy " << k.strategy << " trial " << k.trial
            << " metric " << metric_info(static_cast<Metric>(m)).name;
      EXPECT_EQ(r.histograms, o.histograms);
    }
  }
}

TEST(MonteCarlo, StrategiesAtAPointSeeTheSameTrials) {
  // Common random numbers: the same calibration draw for every strategy of a trial,
  // and another one at another point.
  const ExperimentConfig cfg = parse_experiment(kSweepConfig, "mc.yaml", registry());
  const auto a = calibrated_stages(cfg, TrialKey{0, 0, 3});
  const auto b = calibrated_stages(cfg, TrialKey{0, 2, 3});
  const auto c = calibrated_stages(cfg, TrialKey{1, 0, 3});
  EXPECT_EQ(a[0].v_pi, b[0].v_pi);
  EXPECT_NE(a[0].v_pi, c[0].v_pi);
  const TrialResult r0 = run_trial(cfg, TrialKey{0, 0, 3}, true), r1 = run_trial(cfg, TrialKey{0, 1, 3}, true);
  for (std::size_t i = 0; i < r0.trace.size(); ++i) {
    ASSERT_EQ(r0.trace[i].s_in, r1.trace[i].s_in) << i;      // same drift
    ASSERT_EQ(r0.trace[i].target, r1.trace[i].target) << i;  // same targets
  }
}

TEST(MonteCarlo, StoreResumesAndSkipsFinishedTrials) {
  test::TempDir dir;
  const ExperimentConfig cfg = parse_experiment(kSweepConfig, "mc.yaml", registry());
  RunReport first;
  {
    ResultStore store(dir.path(), cfg, false);
    first = run_experiment(cfg, store, dir.path(), EngineOptions{}, std::cerr);
    EXPECT_EQ(first.computed, 2 * 3 * 12);
    EXPECT_EQ(store.size(), 72u);
  }
  ResultStore again(dir.path(), cfg, false);
  EXPECT_EQ(again.size(), 72u);
  const RunReport second = run_experiment(cfg, again, dir.path(), EngineOptions{}, std::cerr);
  EXPECT_EQ(second.computed, 0);
  EXPECT_EQ(second.reused, 72);
  // The merged histogram holds every period of every stored trial.
  EXPECT_EQ(again.histogram(1, 2, false).total(), 12 * 300);
}

TEST(MonteCarlo, StoreOfAnotherConfigurationIsRefusedUnlessReplaced) {
  test::TempDir dir;
  const ExperimentConfig cfg = parse_experiment(kSweepConfig, "mc.yaml", registry());
  { ResultStore store(dir.path(), cfg, false); }
  std::string text = kSweepConfig;
  text.replace(text.find("seed: 11"), 8, "seed: 12");
  const ExperimentConfig other = parse_experiment(text, "mc.yaml", registry());
  try {
    ResultStore(dir.path(), other, false);
    FAIL() << "a store of another configuration was opened";
  } catch (const StoreError& e) {
    EXPECT_EQ(e.category(), ErrorCategory::failed_precondition) << e.what();
  }
  EXPECT_NO_THROW(ResultStore(dir.path(), other, true));
  // More trials, another stopping rule or other traces are the same identity: extendable.
  text = kSweepConfig;
  text.replace(text.find("trials: 12"), 10, "trials: 20\ntraces: [1]");
  EXPECT_EQ(parse_experiment(text, "mc.yaml", registry()).identity, cfg.identity);
}

TEST(MonteCarlo, StoppingRuleAddsBatchesUntilTheIntervalIsNarrow) {
  const std::string text =
      std::string(kSweepConfig) + "stop: {metric: chord_mean, half_width: 0.004, batch: 8, max_trials: 60}\n";
  const ExperimentConfig cfg = parse_experiment(text, "mc.yaml", registry());
  test::TempDir dir;
  ResultStore store(dir.path(), cfg, false);
  EngineOptions opt;
  opt.threads = 2;
  const RunReport report = run_experiment(cfg, store, dir.path(), opt, std::cerr);
  ASSERT_EQ(report.trials.size(), 2u);
  for (std::int32_t p = 0; p < 2; ++p) {
    const std::int64_t n = report.trials[static_cast<std::size_t>(p)];
    EXPECT_EQ((n - 12) % 8, 0) << n;  // the first 12, then whole batches
    EXPECT_LE(n, 60);
    bool narrow = true;
    for (const auto& values : store.metric(p, Metric::chord_mean, n)) {
      RunningMoments m;
      for (double v : values) m.add(v);
      EXPECT_EQ(m.count(), n);
      narrow = narrow && m.ci_half_width() <= 0.004;
    }
    EXPECT_TRUE(narrow || n == 60) << "stopped at " << n << " with a wide interval";
    if (n > 12) {
      // One batch fewer would not have been enough.
      bool narrow_before = true;
      for (const auto& values : store.metric(p, Metric::chord_mean, n - 8)) {
        RunningMoments m;
        for (double v : values) m.add(v);
        narrow_before = narrow_before && m.ci_half_width() <= 0.004;
      }
      EXPECT_FALSE(narrow_before);
    }
  }
  // The same decisions with one thread.
  test::TempDir dir1;
  ResultStore store1(dir1.path(), cfg, false);
  opt.threads = 1;
  EXPECT_EQ(run_experiment(cfg, store1, dir1.path(), opt, std::cerr).trials, report.trials);
}

// The export's one pass: the summary of trials read one at a time, and comparisons read
// back a group of metrics at a time, equal the comparisons of every trial held at once
// (pairs by trial, in trial order, both values finite), whatever the group size.
TEST(MonteCarlo, StreamedSummaryEqualsTheComparisonsOfEveryTrialHeldAtOnce) {
  test::TempDir dir;
  const ExperimentConfig cfg = parse_experiment(kSweepConfig, "mc.yaml", registry());
  ResultStore store(dir.path(), cfg, false);
  run_experiment(cfg, store, dir.path(), EngineOptions{}, std::cerr);
  for (std::int32_t p = 0; p < 2; ++p) {
    std::vector<StoredTrial> all;
    store.for_each_trial(p, [&](const StoredTrial& t) { all.push_back(t); });
    ASSERT_EQ(all.size(), 3u * 12u);
    ASSERT_TRUE(std::is_sorted(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.key < b.key; }));
    std::vector<PointSummary> got;
    for (const std::size_t bytes : {kComparisonBytes, std::size_t{1}, std::size_t{8 * 36 * 5}}) {
      PointSummarizer s(cfg, store, p, bytes);
      for (const StoredTrial& t : all) s.add(t);
      got.push_back(s.finish());
    }
    ASSERT_EQ(got[0].comparisons.size(), 2 * kMetricCount);
    for (const ComparisonRow& c : got[0].comparisons) {
      RunningMoments want;
      for (const StoredTrial& t : all) {
        if (t.key.strategy != c.strategy) continue;
        for (const StoredTrial& b : all)
          if (b.key.strategy == c.baseline && b.key.trial == t.key.trial && std::isfinite(t.metrics[c.metric]) &&
              std::isfinite(b.metrics[c.metric]))
            want.add(t.metrics[c.metric] - b.metrics[c.metric]);
      }
      EXPECT_EQ(c.diff.count(), want.count());
      EXPECT_TRUE(same_bits(c.diff.mean(), want.mean()) || (std::isnan(want.mean()) && std::isnan(c.diff.mean())));
    }
    for (std::size_t k = 1; k < got.size(); ++k)
      for (std::size_t i = 0; i < got[0].comparisons.size(); ++i) {
        const ComparisonRow &a = got[0].comparisons[i], &b = got[k].comparisons[i];
        EXPECT_EQ(a.strategy, b.strategy);
        EXPECT_EQ(a.metric, b.metric);
        EXPECT_TRUE(same_bits(a.diff.mean(), b.diff.mean()) || std::isnan(a.diff.mean()));
        EXPECT_TRUE(same_bits(a.wilcoxon_p, b.wilcoxon_p));
      }
    EXPECT_EQ(got[0].rows[1].trials, 12);
  }
}

// The background checkpoint copies the log into the file while the store goes on
// reading: then the file alone, read while the store is still open, holds every
// committed trial.
TEST(MonteCarlo, BackgroundCheckpointPutsEveryTrialInTheFileItself) {
  test::TempDir dir;
  const ExperimentConfig cfg = parse_experiment(kSweepConfig, "mc.yaml", registry());
  auto in_file = [&] {  // opened immutable: no log or shared memory is consulted
    const std::string uri = "file:" + (dir.path() / "results.sqlite").string() + "?immutable=1";
    sqlite3* db = nullptr;
    std::int64_t n = -1;
    sqlite3_stmt* q = nullptr;
    if (sqlite3_open_v2(uri.c_str(), &db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr) == SQLITE_OK &&
        sqlite3_prepare_v2(db, "SELECT count(*) FROM trials", -1, &q, nullptr) == SQLITE_OK &&
        sqlite3_step(q) == SQLITE_ROW)
      n = sqlite3_column_int64(q, 0);
    sqlite3_finalize(q);
    sqlite3_close(db);
    return n;
  };
  ResultStore store(dir.path(), cfg, false);
  run_experiment(cfg, store, dir.path(), EngineOptions{}, std::cerr);
  EXPECT_NE(in_file(), 72) << "before the checkpoint the trials are in the log";
  store.checkpoint_in_background();
  std::size_t read = 0;
  for (std::int32_t p = 0; p < 2; ++p) store.for_each_trial(p, [&](const StoredTrial&) { ++read; });
  EXPECT_EQ(read, 72u);
  store.wait_for_checkpoint();
  EXPECT_EQ(in_file(), 72);
}
