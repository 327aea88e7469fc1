#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "framework/core/random.hpp"

using namespace poltrack;

TEST(RandomStream, SameKeySameNumbers) {
  const StreamKey k{42, 3, 17, Purpose::drift};
  RandomStream a(k), b(k);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next_u32(), b.next_u32());
}

TEST(RandomStream, EveryKeyFieldSelectsAnotherStream) {
  const StreamKey base{42, 3, 17, Purpose::drift};
  std::vector<StreamKey> keys = {base};
  keys.push_back({43, 3, 17, Purpose::drift});
  keys.push_back({42ull | (1ull << 40), 3, 17, Purpose::drift});
  keys.push_back({42, 4, 17, Purpose::drift});
  keys.push_back({42, 3, 18, Purpose::drift});
  keys.push_back({42, 3, 17, Purpose::polarimeter});
  std::set<std::uint64_t> firsts;
  for (const auto& k : keys) {
    RandomStream r(k);
    const std::uint64_t x = (std::uint64_t{r.next_u32()} << 32) | r.next_u32();
    firsts.insert(x);
  }
  EXPECT_EQ(firsts.size(), keys.size());
}

TEST(RandomStream, CopiesReplayIndependently) {
  RandomStream a(StreamKey{1, 0, 0, Purpose::strategy});
  for (int i = 0; i < 7; ++i) a.next_u32();
  RandomStream b = a;
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.uniform(), b.uniform());
}

TEST(RandomStream, UniformIsOpenAndUnbiased) {
  RandomStream r(StreamKey{5, 0, 0, Purpose::drift});
  double sum = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GT(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / n, 0.5, 5 * std::sqrt(1.0 / 12 / n));
}

TEST(RandomStream, NormalHasUnitMoments) {
  RandomStream r(StreamKey{6, 0, 0, Purpose::polarimeter});
  const int n = 200000;
  double s1 = 0, s2 = 0, s4 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    ASSERT_TRUE(std::isfinite(x));
    s1 += x;
    s2 += x * x;
    s4 += x * x * x * x;
  }
  EXPECT_NEAR(s1 / n, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(s2 / n, 1.0, 5 * std::sqrt(2.0 / n));
  EXPECT_NEAR(s4 / n, 3.0, 5 * std::sqrt(96.0 / n));
}

TEST(RandomStream, BelowIsUniform) {
  RandomStream r(StreamKey{7, 0, 0, Purpose::targets});
  int counts[4] = {};
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const auto k = r.below(4);
    ASSERT_LT(k, 4u);
    ++counts[k];
  }
  for (int c : counts) EXPECT_NEAR(c, n / 4.0, 5 * std::sqrt(n * 0.25 * 0.75));
  EXPECT_EQ(r.below(1), 0u);
}

// discard(k) lands on the draw a sequential pass reaches after k more draws, from
// every position within a block and across blocks.
TEST(RandomStream, DiscardEqualsDrawingThatMany) {
  const StreamKey key{9, 2, 5, Purpose::bootstrap};
  std::mt19937_64 g(3);
  for (int start = 0; start < 9; ++start)
    for (const std::uint64_t k : {0ull, 1ull, 2ull, 3ull, 4ull, 5ull, 7ull, 8ull, 1000ull, 4099ull, 1ull << 33}) {
      RandomStream skipped(key), walked(key);
      for (int i = 0; i < start; ++i) {
        skipped.next_u32();
        walked.next_u32();
      }
      skipped.discard(k);
      if (k < 10000)
        for (std::uint64_t i = 0; i < k; ++i) walked.next_u32();
      else
        walked.discard(k / 2), walked.discard(k - k / 2);  // the far jump against two halves
      for (int i = 0; i < 9; ++i) ASSERT_EQ(skipped.next_u32(), walked.next_u32()) << start << " + " << k;
    }
  // Random positions and skips.
  for (int rep = 0; rep < 200; ++rep) {
    RandomStream skipped(key), walked(key);
    const auto start = g() % 50, k = g() % 300;
    for (std::uint64_t i = 0; i < start; ++i) skipped.next_u32(), walked.next_u32();
    skipped.discard(k);
    for (std::uint64_t i = 0; i < k; ++i) walked.next_u32();
    ASSERT_EQ(skipped.next_u32(), walked.next_u32());
  }
}
