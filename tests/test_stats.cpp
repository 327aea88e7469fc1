#include <gtest/gtest.h>

#include <random>

#include "framework/stats/stats.hpp"

using namespace poltrack;

TEST(RunningMoments, MatchesTwoPassFormulas) {
  std::mt19937_64 g(1);
  std::normal_distribution<double> n(1e6, 3.0);  // large offset: naive sums would lose digits
  std::vector<double> xs(5000);
  for (double& x : xs) x = n(g);
  RunningMoments m;
  for (double x : xs) m.add(x);
  double mean = 0;
  for (double x : xs) mean += x;
  mean /= xs.size();
  double ss = 0;
  for (double x : xs) ss += (x - mean) * (x - mean);
  EXPECT_NEAR(m.mean(), mean, 1e-14 * 1e6);  // relative 1e-14
  EXPECT_NEAR(m.variance(), ss / (xs.size() - 1), 1e-6);
}

TEST(RunningMoments, MergeEqualsConcatenation) {
  std::mt19937_64 g(2);
  std::uniform_real_distribution<double> u(-5, 5);
  RunningMoments all, a, b, c;
  for (int i = 0; i < 3000; ++i) {
    const double x = u(g);
    all.add(x);
    (i % 3 == 0 ? a : i % 3 == 1 ? b : c).add(x);
  }
  RunningMoments merged = a;
  merged.merge(b);
  merged.merge(c);
  merged.merge(RunningMoments{});
  EXPECT_EQ(merged.count(), all.count());
  EXPECT_NEAR(merged.mean(), all.mean(), 1e-13);
  EXPECT_NEAR(merged.variance(), all.variance(), 1e-12);
}

TEST(RunningMoments, NonFiniteSamplesAreCountedApart) {
  RunningMoments m;
  m.add(1.0);
  m.add(std::nan(""));
  m.add(HUGE_VAL);
  m.add(3.0);
  EXPECT_EQ(m.count(), 2);
  EXPECT_EQ(m.non_finite(), 2);
  EXPECT_DOUBLE_EQ(m.mean(), 2.0);
}

TEST(RunningMoments, EmptyAndSingleAreNaN) {
  RunningMoments m;
  EXPECT_TRUE(std::isnan(m.mean()));
  m.add(1.0);
  EXPECT_EQ(m.mean(), 1.0);
  EXPECT_TRUE(std::isnan(m.variance()));
  EXPECT_TRUE(std::isnan(m.ci_half_width()));
}

TEST(RunningMoments, StudentTHalfWidth) {
  // Samples 1..5: mean 3, sd sqrt(2.5); t(0.975, 4) = 2.7764451051977987.
  RunningMoments m;
  for (int i = 1; i <= 5; ++i) m.add(i);
  EXPECT_NEAR(m.ci_half_width(0.95), 2.7764451051977987 * std::sqrt(2.5) / std::sqrt(5.0), 1e-12);
}

#include "framework/stats/histogram.hpp"
#include "framework/stats/wilcoxon.hpp"

TEST(StudentT, CoverageOfTheMeanIsNinetyFivePercent) {
  std::mt19937_64 g(2024);
  std::normal_distribution<double> n(3.0, 2.0);
  int covered = 0;
  const int samples = 2000;
  for (int s = 0; s < samples; ++s) {
    RunningMoments m;
    for (int i = 0; i < 8; ++i) m.add(n(g));
    const double h = m.ci_half_width(0.95);
    covered += std::abs(m.mean() - 3.0) <= h;
  }
  EXPECT_NEAR(covered / double(samples), 0.95, 0.02);
}

TEST(ErrorHistogram, MergedEqualsHistogramOfConcatenation) {
  std::mt19937_64 g(8);
  std::uniform_real_distribution<double> u(-12, 0.35);
  ErrorHistogram all, parts[3];
  for (int i = 0; i < 30000; ++i) {
    const double x = i % 1000 == 0 ? 0.0 : std::pow(10.0, u(g));
    all.add(x);
    parts[i % 3].add(x);
  }
  ErrorHistogram merged = parts[2];
  merged.merge(parts[0]);
  merged.merge(parts[1]);
  EXPECT_EQ(merged, all);
  EXPECT_EQ(merged.total(), 30000);
}

TEST(ErrorHistogram, CoarseningKeepsCountsAndQuantiles) {
  std::mt19937_64 g(9);
  std::uniform_real_distribution<double> u(-6, 0.3);
  FineHistogram fine;
  ErrorHistogram coarse;
  std::vector<double> xs;
  for (int i = 0; i < 50000; ++i) {
    const double x = std::pow(10.0, u(g));
    fine.add(x);
    coarse.add(x);
    xs.push_back(x);
  }
  EXPECT_EQ(coarsen(fine), coarse);
  std::sort(xs.begin(), xs.end());
  for (double p : {0.5, 0.9, 0.99}) {
    const double exact = xs[static_cast<std::size_t>(p * (xs.size() - 1))];
    EXPECT_NEAR(fine.quantile(p) / exact, 1.0, 0.011) << p;
    EXPECT_NEAR(coarse.quantile(p) / exact, 1.0, 0.045) << p;
  }
}

// A per-trial histogram that knows the bins it used scans only them: the same
// quantiles, the same coarse histogram, and clearing them clears it.
TEST(ErrorHistogram, RangeScansEqualFullScans) {
  std::mt19937_64 g(10);
  for (int trial = 0; trial < 200; ++trial) {
    std::uniform_real_distribution<double> centre(-9, 0.2);
    const double c = centre(g);
    std::normal_distribution<double> spread(c, 0.3);
    FineHistogram h;
    int first = FineHistogram::kBins, last = -1;
    const int n = 1 + trial * 7;
    for (int i = 0; i < n; ++i) {
      const double x = trial % 17 == 0 && i == 0 ? 0.0 : std::pow(10.0, spread(g));  // bin 0 now and then
      const int b = FineHistogram::bin(x);
      h.add(x);
      first = std::min(first, b);
      last = std::max(last, b);
    }
    const double ps[] = {0.5, 0.9, 0.99};
    double full[3], range[3];
    h.quantiles(ps, 3, full);
    h.quantiles(ps, 3, range, first, last, n);
    for (int i = 0; i < 3; ++i) ASSERT_EQ(full[i], range[i]) << trial;
    ASSERT_EQ(coarsen(h), coarsen(h, first, last)) << trial;
    h.clear(first, last);
    ASSERT_EQ(h, FineHistogram{}) << trial;
  }
}

// bin() finds the bin from a table instead of the logarithm: the same bin for random
// values across the range and at every bin edge and the doubles beside it.
template <class H>
void expect_table_bins_equal_log2_bins() {
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> exponent(-32.0, 2.0);
  for (int i = 0; i < 1000000; ++i) {
    const double x = std::exp2(exponent(g));
    ASSERT_EQ(H::bin(x), H::bin_by_log2(x)) << x;
  }
  for (int b = 1; b < H::kBins; ++b)
    for (double edge : {H::lower(b), H::upper(b)})
      for (double x : {std::nextafter(edge, 0.0), edge, std::nextafter(edge, 4.0)})
        ASSERT_EQ(H::bin(x), H::bin_by_log2(x)) << x;
  for (double x : {0.0, -1.0, 0x1p-30, 0x1p-31, 2.0, 1e300, std::nan(""), HUGE_VAL})
    EXPECT_EQ(H::bin(x), H::bin_by_log2(x)) << x;
}

TEST(ErrorHistogram, TableBinsEqualLog2Bins) {
  expect_table_bins_equal_log2_bins<FineHistogram>();
  expect_table_bins_equal_log2_bins<ErrorHistogram>();
}

TEST(ErrorHistogram, EdgesAndDegenerateValues) {
  EXPECT_EQ(ErrorHistogram::bin(0.0), 0);
  EXPECT_EQ(ErrorHistogram::bin(std::nan("")), 0);
  EXPECT_EQ(ErrorHistogram::bin(1e-300), 0);
  EXPECT_EQ(ErrorHistogram::bin(2.0), ErrorHistogram::kBins - 1);
  EXPECT_EQ(ErrorHistogram::bin(1e300), ErrorHistogram::kBins - 1);
  for (double x : {1e-9, 1e-5, 0.01, 0.1, 1.0, 1.99}) {
    const int b = ErrorHistogram::bin(x);
    EXPECT_LE(ErrorHistogram::lower(b), x);
    EXPECT_GT(ErrorHistogram::upper(b), x);
  }
  ErrorHistogram empty;
  EXPECT_TRUE(std::isnan(empty.quantile(0.5)));
}

TEST(Wilcoxon, PublishedExampleHollanderWolfe) {
  // Hollander & Wolfe (1973), p. 29 (the depression data of R's wilcox.test example):
  // paired x - y, exact two-sided p = 0.039 (V = 40, one-sided p = 0.01953).
  const double x[] = {1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
  const double y[] = {0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};
  std::vector<double> d;
  for (int i = 0; i < 9; ++i) d.push_back(x[i] - y[i]);
  const SignedRankResult r = wilcoxon_signed_rank(d);
  EXPECT_EQ(r.n, 9u);
  EXPECT_EQ(r.w_plus, 40.0);
  EXPECT_TRUE(r.exact);
  EXPECT_NEAR(r.p, 0.0390625, 1e-12);  // 2 * 10/512
}

TEST(Wilcoxon, ExactCriticalValues) {
  // n = 10, W+ = 8: P(W+ <= 8) = 25/1024 (the tabled two-sided 5% critical value).
  std::vector<double> d = {1, -2, 3, 4, -5, -6, -7, -8, -9, -10};
  SignedRankResult r = wilcoxon_signed_rank(d);
  EXPECT_EQ(r.w_plus, 8.0);
  EXPECT_NEAR(r.p, 2 * 25.0 / 1024.0, 1e-15);
  // n = 6, all positive: the most extreme outcome, p = 2 / 64.
  r = wilcoxon_signed_rank({0.1, 0.2, 0.3, 0.4, 0.5, 0.6});
  EXPECT_NEAR(r.p, 2.0 / 64.0, 1e-15);
  // Zeros are dropped; nothing left gives p = 1.
  EXPECT_EQ(wilcoxon_signed_rank({0.0, 0.0}).p, 1.0);
  EXPECT_EQ(wilcoxon_signed_rank({0.0, 0.3}).n, 1u);
}

// Beyond 50 differences, the normal approximation with its tie and continuity
// corrections, against R's wilcox.test(d, exact = FALSE, correct = TRUE) (R 4.2) on
// three samples with many ties and zeros: V and the p-value to 1e-12.
TEST(Wilcoxon, NormalApproximationWithTiesMatchesR) {
  struct Case {
    std::size_t n;
    double v, p;
  };
  const Case published[] = {
      {73, 1860.0, 0.0049572740418920864}, {77, 1954.5, 0.021517425861727696}, {80, 1008.0, 0.0032448446237565618}};
  for (int c = 0; c < 3; ++c) {
    std::vector<double> d;
    for (int i = 1; i <= 80; ++i) {
      if (c == 0) d.push_back(static_cast<double>((i * 7) % 11 - 4));
      if (c == 1) d.push_back(static_cast<double>((i * 13) % 29 - 12));
      if (c == 2) d.push_back(-static_cast<double>((i * 5) % 9 - 3) + (i % 3 == 0 ? 0.5 : 0.0));
    }
    const SignedRankResult r = wilcoxon_signed_rank(d);
    EXPECT_FALSE(r.exact);
    EXPECT_EQ(r.n, published[c].n) << "sample " << c;
    EXPECT_EQ(r.w_plus, published[c].v) << "sample " << c;
    EXPECT_NEAR(r.p, published[c].p, 1e-12 * published[c].p + 1e-15) << "sample " << c;
  }
}

TEST(Wilcoxon, NormalApproximationAgreesWithExactNearFifty) {
  std::mt19937_64 g(3);
  std::normal_distribution<double> n(0.3, 1.0);
  std::vector<double> d50, d51;
  for (int i = 0; i < 50; ++i) d50.push_back(n(g));
  d51 = d50;
  d51.push_back(1e-9);  // smallest rank: nearly the same statistic
  const SignedRankResult exact = wilcoxon_signed_rank(d50), approx = wilcoxon_signed_rank(d51);
  EXPECT_TRUE(exact.exact);
  EXPECT_FALSE(approx.exact);
  EXPECT_NEAR(approx.p, exact.p, 0.1 * exact.p + 0.002);
}
