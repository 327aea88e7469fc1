#include <gtest/gtest.h>

#include <algorithm>

#include "framework/loop/recorder.hpp"

using namespace poltrack;

namespace {
struct Period {
  double chord;
  bool moved;
  Phase phase;
  double va;
  bool transient = false;
};

TrialMetrics record(const std::vector<Period>& ps, Recorder& rec) {
  rec.start(static_cast<std::int64_t>(ps.size()), true);
  const Stokes s(1, 0, 0);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    Voltages v = Voltages::zeros(1);
    v[0] = ps[i].va;
    v[1] = -ps[i].va / 2;
    rec.record(static_cast<std::int64_t>(i + 1), PeriodRecord{&s, &s, &s, &s, &v, ps[i].chord, nullptr, ps[i].phase,
                                                              ps[i].moved, ps[i].transient, false, false, false});
  }
  return rec.finish();
}

double type7(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double h = p * (v.size() - 1);
  const auto lo = static_cast<std::size_t>(h);
  return v[lo] + (h - lo) * (v[std::min(lo + 1, v.size() - 1)] - v[lo]);
}
}  // namespace

TEST(Recorder, RecoveryTrackingAndCounts) {
  const std::vector<Period> ps = {{1.4, true, Phase::hold, 0},       {0.05, false, Phase::rotation, 3},
                                  {0.005, false, Phase::sgd, 3.1},   {0.02, false, Phase::probe, 3.3},
                                  {0.02, false, Phase::probe, 2.9},  {1.0, true, Phase::sgd, 3},
                                  {0.5, false, Phase::rotation, -4}, {0.2, false, Phase::rotation, -5},
                                  {0.3, false, Phase::rotation, -6}, {0.09, false, Phase::rotation, 8}};
  Recorder rec;
  const TrialMetrics m = record(ps, rec);
  EXPECT_EQ(m[Metric::target_changes], 2);
  EXPECT_EQ(m[Metric::recover1_mean], 2.5);  // 1 and 4 periods
  EXPECT_EQ(m[Metric::recover1_max], 4);
  EXPECT_EQ(m[Metric::recover1_never], 0);
  EXPECT_EQ(m[Metric::recover2_mean], 2);  // only the first change got there
  EXPECT_EQ(m[Metric::recover2_never], 1);
  EXPECT_EQ(m[Metric::recover1_spent], 5);  // 1 + 4
  EXPECT_EQ(m[Metric::recover2_spent], 7);  // 2, and periods 6..10 of the change that never got there
  EXPECT_EQ(m[Metric::transients], 0);
  EXPECT_EQ(m[Metric::transient1_spent], 0);
  EXPECT_TRUE(std::isnan(m[Metric::transient1_mean]));
  EXPECT_DOUBLE_EQ(m[Metric::frac_chord_gt_0p1], 0.5);
  EXPECT_EQ(m[Metric::hold_periods], 1);
  EXPECT_EQ(m[Metric::rotation_periods], 5);
  EXPECT_EQ(m[Metric::sgd_periods], 2);
  EXPECT_EQ(m[Metric::probe_periods], 2);
  EXPECT_EQ(m[Metric::v_min], -6);
  EXPECT_EQ(m[Metric::v_max], 8);

  std::vector<double> all, track;
  for (const auto& p : ps) {
    all.push_back(p.chord);
    if (!p.moved) track.push_back(p.chord);
  }
  double sum = 0, tsum = 0, pen = 0;
  for (double c : all) sum += c, pen += -10 * std::log10(1 - c * c / 4);
  for (double c : track) tsum += c;
  EXPECT_NEAR(m[Metric::chord_mean], sum / all.size(), 1e-15);
  EXPECT_NEAR(m[Metric::track_chord_mean], tsum / track.size(), 1e-15);
  EXPECT_NEAR(m[Metric::penalty_db_mean], pen / all.size(), 1e-12);
  // Histogram percentiles of ten values: the rank p (n - 1) falls between two order statistics.
  std::vector<double> sorted = all;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_GE(m[Metric::chord_p50], sorted[4]);
  EXPECT_LE(m[Metric::chord_p50], sorted[5]);
  EXPECT_GE(m[Metric::chord_p90], sorted[8]);
  EXPECT_LE(m[Metric::chord_p90], sorted[9]);
  EXPECT_LE(m[Metric::track_chord_p99], 0.5);
  EXPECT_GE(m[Metric::track_chord_p99], 0.3 * 0.98);
  EXPECT_EQ(m[Metric::chord_max], 1.4);
  EXPECT_EQ(m[Metric::track_chord_max], 0.5);
  std::vector<double> angles;
  for (double c : all) angles.push_back(angle_from_chord(c));
  EXPECT_NEAR(m[Metric::angle_p90], angle_from_chord(m[Metric::chord_p90]), 1e-15);
  EXPECT_NEAR(m[Metric::angle_max], angle_from_chord(1.4), 1e-15);
  EXPECT_EQ(rec.trace().size(), ps.size());
  EXPECT_EQ(rec.trace()[3].phase, Phase::probe);
}

TEST(Recorder, PercentilesOfLongTrialsMatchOrderStatistics) {
  // Log-uniform errors over six decades: histogram percentiles within the 1.1% bins.
  std::vector<Period> ps;
  std::uint64_t x = 88172645463325252ull;
  for (int i = 0; i < 20000; ++i) {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    const double u = static_cast<double>(x >> 11) * 0x1p-53;
    ps.push_back({std::pow(10.0, -6.0 + 6.0 * u), i == 0, Phase::sgd, 0});
  }
  Recorder rec;
  const TrialMetrics m = record(ps, rec);
  std::vector<double> all;
  for (const auto& p : ps) all.push_back(p.chord);
  for (auto [metric, p] : {std::pair{Metric::chord_p50, 0.5}, {Metric::chord_p90, 0.9}, {Metric::chord_p99, 0.99}}) {
    const double exact = type7(all, p);
    EXPECT_NEAR(m[metric] / exact, 1.0, 0.011) << p;
  }
  EXPECT_EQ(m[Metric::chord_max], *std::max_element(all.begin(), all.end()));
}

TEST(Recorder, ChangeAlreadyBelowThresholdScoresZero) {
  // A change whose own period is already on target recovers in 0 periods.
  Recorder rec;
  const TrialMetrics m = record({{0.05, true, Phase::hold, 0}, {0.001, false, Phase::sgd, 0}}, rec);
  EXPECT_EQ(m[Metric::recover1_mean], 0);
  EXPECT_EQ(m[Metric::recover2_mean], 1);
}

TEST(Recorder, NoDataGivesNaNNotGarbage) {
  Recorder rec;
  // Every period is a change: no tracking periods, and nothing ever recovers.
  const TrialMetrics m = record({{1.0, true, Phase::hold, 0}, {1.2, true, Phase::hold, 0}}, rec);
  EXPECT_TRUE(std::isnan(m[Metric::track_chord_mean]));
  EXPECT_TRUE(std::isnan(m[Metric::track_chord_p99]));
  EXPECT_TRUE(std::isnan(m[Metric::recover1_mean]));
  EXPECT_EQ(m[Metric::recover1_never], 2);
  EXPECT_EQ(m[Metric::recover1_spent], 2);  // each ran out after its own period
}

TEST(Recorder, TransientsAreTimedFromTheFirstDisturbedPeriodToTheReturnAfterThePeak) {
  Recorder rec;
  const auto p = [](double chord, bool transient = false) { return Period{chord, false, Phase::sgd, 0, transient}; };
  // Transient at 2: above 0.1 from 3, peak at 4, back below 0.1 at 5 (the spike at 6 is under the
  // peak) and below 0.01 at 7. Transient at 8: disturbed from 9, still up when the trial ends at 10.
  const TrialMetrics m = record(
      {p(0.005), p(0.005, true), p(0.2), p(0.5), p(0.05), p(0.2), p(0.005), p(0.005, true), p(0.3), p(0.4)}, rec);
  EXPECT_EQ(m[Metric::transients], 2);
  EXPECT_EQ(m[Metric::transient1_mean], 2);
  EXPECT_EQ(m[Metric::transient1_never], 1);
  EXPECT_EQ(m[Metric::transient1_spent], 4);  // 2, and periods 9..10
  EXPECT_EQ(m[Metric::transient2_mean], 4);
  EXPECT_EQ(m[Metric::transient2_never], 1);
  EXPECT_EQ(m[Metric::transient2_spent], 6);
  EXPECT_EQ(m[Metric::target_changes], 0);
  EXPECT_EQ(rec.transient_recovery(0).counts()[2], 1);
  EXPECT_EQ(rec.transient_recovery(0).never(), 1);
  EXPECT_EQ(rec.transient_recovery(1).counts()[4], 1);
}

// ... and costs one period in the expected running time (its `spent`), as COCO charges
// at least one evaluation.
TEST(Recorder, AnUndisturbedTransientRecoversInZeroPeriodsAndIsChargedOne) {
  Recorder rec;
  const auto p = [](double chord, bool transient = false) { return Period{chord, false, Phase::sgd, 0, transient}; };
  // The second transient's new peak (0.3 at 5) after a return at 4 restarts the wait for the return.
  const TrialMetrics m = record({p(0.005, true), p(0.008), p(0.2, true), p(0.05), p(0.3), p(0.06)}, rec);
  EXPECT_EQ(m[Metric::transients], 2);
  EXPECT_EQ(m[Metric::transient1_mean], 1.5);  // 0 and 6 - 3
  EXPECT_EQ(m[Metric::transient1_never], 0);
  EXPECT_EQ(m[Metric::transient1_spent], 4);  // 1 + 3
  EXPECT_EQ(m[Metric::transient2_mean], 0);   // the first; the second never got below 0.01
  EXPECT_EQ(m[Metric::transient2_never], 1);
  EXPECT_EQ(m[Metric::transient2_spent], 5);  // 1, and periods 3..6
}

TEST(Recorder, RestartsCleanly) {
  Recorder rec;
  record({{1.0, true, Phase::hold, 5}, {0.5, false, Phase::rotation, 6}}, rec);
  const TrialMetrics m = record({{0.2, true, Phase::sgd, 1}}, rec);
  EXPECT_EQ(m[Metric::target_changes], 1);
  EXPECT_EQ(m[Metric::hold_periods], 0);
  EXPECT_EQ(m[Metric::v_max], 1);
  EXPECT_EQ(m[Metric::chord_mean], 0.2);
}

TEST(Recorder, RecoveryHistogramsCountEveryChange) {
  Recorder rec;
  // Changes at periods 1 (recovers in 1 and 4 periods for 0.1 and 0.01), 6 (0.1 after 4; never 0.01).
  const std::vector<Period> ps = {{1.4, true, Phase::hold, 0},       {0.05, false, Phase::rotation, 3},
                                  {0.02, false, Phase::sgd, 3.1},    {0.02, false, Phase::probe, 3.3},
                                  {0.005, false, Phase::probe, 2.9}, {1.0, true, Phase::sgd, 3},
                                  {0.5, false, Phase::rotation, -4}, {0.2, false, Phase::rotation, -5},
                                  {0.3, false, Phase::rotation, -6}, {0.09, false, Phase::rotation, 8}};
  const TrialMetrics m = record(ps, rec);
  const RecoveryHistogram& a = rec.recovery(0);
  const RecoveryHistogram& b = rec.recovery(1);
  EXPECT_EQ(a.events(), m[Metric::target_changes]);
  EXPECT_EQ(b.events(), m[Metric::target_changes]);
  EXPECT_EQ(a.counts()[1], 1);
  EXPECT_EQ(a.counts()[4], 1);
  EXPECT_EQ(a.never(), 0);
  EXPECT_EQ(b.counts()[4], 1);
  EXPECT_EQ(b.never(), m[Metric::recover2_never]);
  // A restart forgets the previous trial.
  record({{0.2, true, Phase::sgd, 1}}, rec);
  EXPECT_EQ(rec.recovery(0).events(), 1);
  EXPECT_EQ(rec.recovery(0).never(), 1);
}

TEST(RecoveryHistogram, BinsAreExactIntegerIntervalsThatTileTheLine) {
  using H = RecoveryHistogram;
  for (std::int64_t n = 0; n < H::kExact; ++n) {
    EXPECT_EQ(H::bin(n), n);
    EXPECT_EQ(H::first_of(H::bin(n)), n);
    EXPECT_EQ(H::last_of(H::bin(n)), n);
  }
  EXPECT_EQ(H::bin(-5), 0);
  // Consecutive timed bins tile the integers without gaps or overlaps, about 4.4% wide.
  for (int b = 0; b + 1 < H::kTimed; ++b) {
    ASSERT_EQ(H::last_of(b) + 1, H::first_of(b + 1)) << b;
    ASSERT_LE(H::first_of(b), H::last_of(b)) << b;
    if (b >= H::kExact) {
      // 2^(1/16) - 1 = 4.4% of the bin's start, plus at most one from rounding the edges to integers.
      EXPECT_LE(static_cast<double>(H::last_of(b) - H::first_of(b)), 0.0443 * static_cast<double>(H::first_of(b)) + 1)
          << b;
    }
  }
  // Every time lands in the bin whose interval holds it: edges, their neighbours and random times (fixed seed).
  std::vector<std::int64_t> probe;
  for (int b = H::kExact; b < H::kTimed; ++b)
    for (std::int64_t d : {-1, 0, 1}) probe.push_back(H::first_of(b) + d);
  std::uint64_t x = 0x9E3779B97F4A7C15ull;
  for (int i = 0; i < 20000; ++i) {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    probe.push_back(static_cast<std::int64_t>(x >> (24 + i % 40)));
  }
  for (std::int64_t n : probe) {
    if (n < 0 || n > H::last_of(H::kTimed - 1)) continue;
    const int b = H::bin(n);
    ASSERT_LE(H::first_of(b), n) << n;
    ASSERT_GE(H::last_of(b), n) << n;
  }
  EXPECT_EQ(H::bin(std::int64_t{1} << 50), H::kTimed - 1);  // beyond the range: the last timed bin
  H h, g;
  h.add(3);
  h.add(1000);
  h.add_never();
  g.add(3);
  g.merge(h);
  EXPECT_EQ(g.events(), 4);
  EXPECT_EQ(g.never(), 1);
  EXPECT_EQ(g.counts()[3], 2);
}
