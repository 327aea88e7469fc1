// The Kaplan-Meier summary of censored per-trial values (framework/stats/kaplan_meier,
// docs/design.md §11), against textbook values: the product-limit curve and its
// Greenwood standard errors step by step, and the median with its plain-band interval.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "framework/stats/kaplan_meier.hpp"

using namespace poltrack;

namespace {

using Values = std::vector<std::pair<double, bool>>;

// Freireich et al.'s leukemia trial (weeks of remission; true: censored), the textbook
// Kaplan-Meier example (Klein & Moeschberger, Survival Analysis, Table 4.1A).
const Values& six_mp() {
  static const Values v = {{6, false},  {6, false},  {6, false},  {6, true},   {7, false}, {9, true},  {10, false},
                           {10, true},  {11, true},  {13, false}, {16, false}, {17, true}, {19, true}, {20, true},
                           {22, false}, {23, false}, {25, true},  {32, true},  {32, true}, {34, true}, {35, true}};
  return v;
}

// Its placebo arm: 21 relapses, none censored.
Values placebo() {
  Values v;
  for (double t : {1, 1, 2, 2, 3, 4, 4, 5, 5, 8, 8, 8, 8, 11, 11, 12, 12, 15, 17, 22, 23}) v.emplace_back(t, false);
  return v;
}

struct Published {
  double x, at_risk, survival, se;
};

}  // namespace

// The curve and Greenwood's standard error at every relapse time, as the textbook
// tabulates them (and R's survival 3.5 prints them, to the 6 digits given here).
TEST(KaplanMeier, CurveAndGreenwoodErrorsOfTheTextbookExample) {
  const Published table[] = {{6, 21, 0.857143, 0.076360},  {7, 17, 0.806723, 0.086935},  {10, 15, 0.752941, 0.096350},
                             {13, 12, 0.690196, 0.106815}, {16, 11, 0.627451, 0.114054}, {22, 7, 0.537815, 0.128234},
                             {23, 6, 0.448179, 0.134591}};
  const std::vector<KaplanMeierStep> curve = kaplan_meier_curve(six_mp());
  ASSERT_EQ(curve.size(), std::size(table));
  for (std::size_t i = 0; i < curve.size(); ++i) {
    EXPECT_EQ(curve[i].x, table[i].x);
    EXPECT_EQ(curve[i].at_risk, table[i].at_risk) << "at " << table[i].x;
    EXPECT_NEAR(curve[i].survival, table[i].survival, 1e-6) << "at " << table[i].x;
    EXPECT_NEAR(curve[i].se, table[i].se, 1e-6) << "at " << table[i].x;
  }
}

// The median and its 95% interval from the plain (linear) Greenwood band, as R's
// survfit(conf.type = "plain") gives them: 6-MP 23 weeks [13, unbounded), placebo
// 8 weeks [4, 11].
TEST(KaplanMeier, MedianAndItsIntervalOfTheTextbookExample) {
  const KaplanMeierMedian k = kaplan_meier_median(six_mp());
  EXPECT_EQ(k.median, 23.0);
  EXPECT_EQ(k.ci95_lo, 13.0);
  EXPECT_TRUE(std::isnan(k.ci95_hi));  // S + 1.96 se stays above 1/2 (12 of 21 censored)
  EXPECT_EQ(k.events, 9);
  EXPECT_EQ(k.censored, 12);
  const KaplanMeierMedian p = kaplan_meier_median(placebo());
  EXPECT_EQ(p.median, 8.0);
  EXPECT_EQ(p.ci95_lo, 4.0);
  EXPECT_EQ(p.ci95_hi, 11.0);
  EXPECT_EQ(p.events, 21);
  EXPECT_EQ(p.censored, 0);
}

// Without censoring the curve is the empirical survival function and Greenwood's
// variance the binomial one, S (1 - S) / n: random samples with ties.
TEST(KaplanMeier, WithoutCensoringGreenwoodIsTheBinomialError) {
  std::mt19937_64 g(11);
  for (int rep = 0; rep < 50; ++rep) {
    const int n = 2 + static_cast<int>(g() % 60);
    Values v;
    std::vector<double> x;
    for (int i = 0; i < n; ++i) {
      x.push_back(static_cast<double>(g() % 25));  // ties on purpose
      v.emplace_back(x.back(), false);
    }
    for (const KaplanMeierStep& st : kaplan_meier_curve(v)) {
      const double above = static_cast<double>(std::count_if(x.begin(), x.end(), [&](double y) { return y > st.x; }));
      const double s = above / n;
      EXPECT_NEAR(st.survival, s, 1e-12) << "n " << n << " at " << st.x;
      EXPECT_NEAR(st.se, std::sqrt(s * (1.0 - s) / n), 1e-12) << "n " << n << " at " << st.x;
    }
  }
}

TEST(KaplanMeier, WithoutCensoringItIsTheLowerSampleMedian) {
  std::mt19937_64 g(7);
  for (int rep = 0; rep < 50; ++rep) {
    Values v;
    std::vector<double> x;
    const int n = 1 + static_cast<int>(g() % 40);
    for (int i = 0; i < n; ++i) {
      x.push_back(std::uniform_real_distribution<double>(0, 1)(g));
      v.emplace_back(x.back(), false);
    }
    std::sort(x.begin(), x.end());
    const KaplanMeierMedian k = kaplan_meier_median(v);
    EXPECT_EQ(k.median, x[static_cast<std::size_t>((n + 1) / 2 - 1)]) << n;
    EXPECT_LE(k.ci95_lo, k.median);
    if (!std::isnan(k.ci95_hi)) {
      EXPECT_GE(k.ci95_hi, k.median);
    }
  }
}

TEST(KaplanMeier, AllCensoredOrEmptyHasNoMedian) {
  EXPECT_TRUE(std::isnan(kaplan_meier_median({{1.0, true}, {2.0, true}}).median));
  EXPECT_TRUE(kaplan_meier_curve({{1.0, true}, {2.0, true}}).empty());
  const KaplanMeierMedian empty = kaplan_meier_median({{std::nan(""), false}});
  EXPECT_TRUE(std::isnan(empty.median));
  EXPECT_EQ(empty.events, 0);
}
