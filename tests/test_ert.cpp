// COCO's expected running time and its bootstrap interval (framework/stats/ert.hpp).
#include <gtest/gtest.h>

#include <oneapi/tbb/task_arena.h>
#include <cmath>
#include <cstring>

#include <algorithm>
#include <random>

#include "framework/stats/ert.hpp"

using namespace poltrack;

namespace {

RandomStream stream(std::uint32_t k = 0) { return RandomStream(StreamKey{42, k, 0, Purpose::bootstrap}); }

// n trials of `events` events each; an event recovers with probability p after a
// geometric time of mean `mean`, and otherwise runs for `window` periods.
std::vector<RecoveryRuns> simulated(int n, int events, double p, double mean, double window, unsigned seed) {
  std::mt19937_64 g(seed);
  std::bernoulli_distribution ok(p);
  std::geometric_distribution<int> time(1.0 / (mean + 1.0));
  std::vector<RecoveryRuns> out;
  for (int i = 0; i < n; ++i) {
    RecoveryRuns r{static_cast<double>(events), 0.0, 0.0};
    for (int e = 0; e < events; ++e) {
      const bool recovered = ok(g);
      r.recovered += recovered ? 1.0 : 0.0;
      r.spent += recovered ? time(g) : window;
    }
    out.push_back(r);
  }
  return out;
}

// The bootstrap written plainly, one resample after another on one stream: the
// interval the library's grouped, parallel bootstrap must equal bit for bit.
std::pair<double, double> plain_bootstrap(const std::vector<RecoveryRuns>& trials, RandomStream rng, int resamples) {
  const auto n = static_cast<std::uint32_t>(trials.size());
  std::vector<double> erts;
  for (int b = 0; b < resamples; ++b) {
    RecoveryRuns sum;
    for (std::uint32_t i = 0; i < n; ++i) {
      const RecoveryRuns& t = trials[(std::uint64_t{rng.next_u32()} * n) >> 32];
      sum.events += t.events;
      sum.recovered += t.recovered;
      sum.spent += t.spent;
    }
    erts.push_back(sum.events == 0.0 ? INFINITY : sum.recovered > 0 ? sum.spent / sum.recovered : INFINITY);
  }
  std::sort(erts.begin(), erts.end());
  auto at = [&](double q) {
    return erts[std::min(static_cast<std::size_t>(std::ceil(q * resamples)) - 1, erts.size() - 1)];
  };
  return {at(0.025), at(0.975)};
}

}  // namespace

TEST(ExpectedRunningTime, IsTheRatioOfPeriodsSpentToRecoveries) {
  const ExpectedRunningTime e = expected_running_time({{3, 3, 12}, {2, 1, 30}, {1, 0, 50}}, stream());
  EXPECT_EQ(e.events, 6);
  EXPECT_EQ(e.recovered, 4);
  EXPECT_EQ(e.spent, 92);
  EXPECT_DOUBLE_EQ(e.ert, 23.0);
  EXPECT_LE(e.ci95_lo, e.ert);
  EXPECT_GE(e.ci95_hi, e.ert);
}

TEST(ExpectedRunningTime, WithEveryEventRecoveredItIsTheMeanRecoveryTime) {
  const ExpectedRunningTime e = expected_running_time({{2, 2, 8}, {2, 2, 8}, {2, 2, 8}}, stream());
  EXPECT_DOUBLE_EQ(e.ert, 4.0);
  EXPECT_DOUBLE_EQ(e.ci95_lo, 4.0);  // identical trials: every resample is the same
  EXPECT_DOUBLE_EQ(e.ci95_hi, 4.0);
}

TEST(ExpectedRunningTime, DegenerateCasesAreDefined) {
  const ExpectedRunningTime none = expected_running_time({{2, 0, 100}, {1, 0, 40}}, stream());
  EXPECT_TRUE(std::isinf(none.ert) && none.ert > 0);
  EXPECT_TRUE(std::isinf(none.ci95_lo) && std::isinf(none.ci95_hi));
  const ExpectedRunningTime empty = expected_running_time({{0, 0, 0}, {0, 0, 0}}, stream());
  EXPECT_TRUE(std::isnan(empty.ert));
  EXPECT_TRUE(std::isnan(expected_running_time({}, stream()).ert));
  // A trial with a non-finite count is left out, not propagated.
  const ExpectedRunningTime nan = expected_running_time({{2, 2, 6}, {NAN, 1, 1}, {1, 1, INFINITY}}, stream());
  EXPECT_EQ(nan.events, 2);
  EXPECT_DOUBLE_EQ(nan.ert, 3.0);
  // A few trials with all but one failing: the upper end of the interval is unbounded.
  const ExpectedRunningTime rare = expected_running_time({{1, 1, 5}, {1, 0, 50}, {1, 0, 50}, {1, 0, 50}}, stream());
  EXPECT_DOUBLE_EQ(rare.ert, 155.0);
  EXPECT_TRUE(std::isinf(rare.ci95_hi));
  EXPECT_TRUE(std::isfinite(rare.ci95_lo));
}

TEST(ExpectedRunningTime, TheSameStreamResamplesTheSameTrials) {
  const auto a = simulated(50, 3, 0.8, 10, 200, 1);
  const ExpectedRunningTime x = expected_running_time(a, stream()), y = expected_running_time(a, stream());
  EXPECT_EQ(x.ci95_lo, y.ci95_lo);
  EXPECT_EQ(x.ci95_hi, y.ci95_hi);
  const ExpectedRunningTime z = expected_running_time(a, stream(1));
  EXPECT_NE(x.ci95_lo, z.ci95_lo);
}

TEST(ExpectedRunningTime, TheIntervalCoversTheTruthAndNarrowsAsOneOverRootN) {
  // True ERT: (p mean + (1 - p) window) / p = (0.8 * 10 + 0.2 * 200) / 0.8 = 60 periods.
  const double truth = (0.8 * 10 + 0.2 * 200) / 0.8;
  int covered = 0;
  const int reps = 100;
  for (int r = 0; r < reps; ++r) {
    const ExpectedRunningTime e =
        expected_running_time(simulated(200, 3, 0.8, 10, 200, 100 + r), stream(static_cast<std::uint32_t>(r)), 500);
    covered += e.ci95_lo <= truth && truth <= e.ci95_hi;
  }
  EXPECT_GE(covered, 88);  // nominal 95 of 100; the binomial 1st percentile is about 89
  EXPECT_LE(covered, 100);
  const ExpectedRunningTime small = expected_running_time(simulated(100, 3, 0.8, 10, 200, 7), stream());
  const ExpectedRunningTime large = expected_running_time(simulated(1600, 3, 0.8, 10, 200, 7), stream());
  const double ratio = (small.ci95_hi - small.ci95_lo) / (large.ci95_hi - large.ci95_lo);
  EXPECT_NEAR(ratio, 4.0, 1.2);
}

// Beyond kErtBootstrapTrials trials the interval is the delta method's: for such
// samples it is the bootstrap's interval to within a few percent of its width.
TEST(ExpectedRunningTime, BeyondTheBootstrapsSizeTheDeltaIntervalAgreesWithIt) {
  std::vector<RecoveryRuns> runs = simulated(static_cast<int>(kErtBootstrapTrials) + 1, 3, 0.8, 10, 200, 11);
  const ExpectedRunningTime delta = expected_running_time(runs, stream());
  runs.pop_back();
  const ExpectedRunningTime boot = expected_running_time(runs, stream());
  const double width = boot.ci95_hi - boot.ci95_lo;
  EXPECT_GT(width, 0.0);
  EXPECT_NEAR(delta.ci95_hi - delta.ci95_lo, width, 0.1 * width);
  EXPECT_NEAR(0.5 * (delta.ci95_lo + delta.ci95_hi), delta.ert, 1e-9 * delta.ert) << "symmetric";
  EXPECT_NEAR(delta.ert, boot.ert, 0.02 * boot.ert);
  EXPECT_NEAR(delta.ci95_lo, boot.ci95_lo, 0.1 * width);
}

// Computed together, samples get exactly what each would alone: the same stream, the
// same resampled indices, the same sums in the same order.
TEST(ExpectedRunningTime, TogetherEqualsAloneBitForBit) {
  std::vector<std::vector<RecoveryRuns>> samples = {simulated(40, 3, 0.8, 10, 200, 21),
                                                    simulated(40, 1, 0.5, 4, 50, 22),
                                                    simulated(25, 2, 0.9, 7, 80, 23),
                                                    {},
                                                    simulated(40, 2, 0.0, 1, 30, 24)};
  samples.push_back(simulated(static_cast<int>(kErtBootstrapTrials) + 5, 1, 0.7, 5, 40, 25));
  samples[1][3].spent = NAN;  // left out: this sample has 39 trials, not 40
  const std::vector<ExpectedRunningTime> together = expected_running_times(samples, stream(3));
  ASSERT_EQ(together.size(), samples.size());
  for (std::size_t j = 0; j < samples.size(); ++j) {
    const ExpectedRunningTime alone = expected_running_time(samples[j], stream(3));
    EXPECT_EQ(std::memcmp(&alone, &together[j], sizeof alone), 0) << "sample " << j;
  }
}

// Any number of samples (groups of columns and a remainder), any thread count: each
// interval is the plain sequential bootstrap's, bit for bit.
TEST(ExpectedRunningTime, TheParallelBootstrapEqualsThePlainOneForAnyThreadCount) {
  for (const std::size_t g : {1u, 3u, 4u, 5u, 9u}) {
    std::vector<std::vector<RecoveryRuns>> samples;
    for (std::size_t j = 0; j < g; ++j)
      samples.push_back(simulated(57, 1 + static_cast<int>(j % 3), 0.3 + 0.07 * static_cast<double>(j), 6, 90,
                                  static_cast<unsigned>(31 + j)));
    for (const int threads : {1, 2}) {
      std::vector<ExpectedRunningTime> got;
      tbb::task_arena(threads).execute([&] { got = expected_running_times(samples, stream(5), 301); });
      for (std::size_t j = 0; j < g; ++j) {
        const auto [lo, hi] = plain_bootstrap(samples[j], stream(5), 301);
        EXPECT_EQ(std::memcmp(&got[j].ci95_lo, &lo, sizeof lo), 0) << g << " samples, " << threads << " threads";
        EXPECT_EQ(std::memcmp(&got[j].ci95_hi, &hi, sizeof hi), 0) << g << " samples, " << threads << " threads";
        EXPECT_LT(got[j].ci95_lo, got[j].ci95_hi);
      }
    }
  }
}

// Beyond the bootstrap's size the interval is the delta method's, its sum of squares
// from a second pass over the trials in their order: the numbers of the formula
// written plainly over every finite trial, bit for bit.
TEST(ExpectedRunningTime, TheDeltaIntervalIsTheFormulaOverEveryTrial) {
  std::vector<RecoveryRuns> runs = simulated(static_cast<int>(kErtBootstrapTrials) + 77, 3, 0.8, 10, 200, 41);
  runs[5].spent = NAN;  // left out of every sum
  double events = 0, recovered = 0, spent = 0, n = 0;
  for (const RecoveryRuns& t : runs)
    if (std::isfinite(t.spent)) events += t.events, recovered += t.recovered, spent += t.spent, n += 1;
  const double ert = spent / recovered;
  double ss = 0;
  for (const RecoveryRuns& t : runs)
    if (std::isfinite(t.spent)) {
      const double u = t.spent - ert * t.recovered;
      ss += u * u;
    }
  const double h = 1.96 * std::sqrt(ss / ((n - 1.0) * n)) / (recovered / n);
  const double lo = ert - h, hi = ert + h;
  const ExpectedRunningTime e = expected_running_time(runs, stream());
  EXPECT_EQ(e.events, events);
  EXPECT_EQ(std::memcmp(&e.ert, &ert, sizeof ert), 0);
  EXPECT_EQ(std::memcmp(&e.ci95_lo, &lo, sizeof lo), 0);
  EXPECT_EQ(std::memcmp(&e.ci95_hi, &hi, sizeof hi), 0);
  // Without its second pass a sample beyond the bootstrap's size has no interval.
  ErtSample alone;
  for (const RecoveryRuns& t : runs) alone.add(t);
  ASSERT_TRUE(alone.needs_residuals());
  EXPECT_TRUE(alone.kept().empty());
  EXPECT_TRUE(std::isnan(expected_running_times({alone}, stream()).front().ci95_lo));
}
