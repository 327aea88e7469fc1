#include <gtest/gtest.h>

#include <random>

#include "framework/stats.hpp"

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
