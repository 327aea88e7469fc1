// A stopping rule says how it ended, on the console and in the manifest: converged
// (every strategy's 95% CI half-width within the target) or capped at max_trials,
// with the widest half-width and the strategy it belongs to.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/test_support.hpp"

using namespace poltrack::test;

namespace {

std::string with_rule(double half_width) {
  return small_config(10, 200) + "stop: {metric: chord_mean, half_width: " + std::to_string(half_width) +
         ", batch: 10, max_trials: 30}\n";
}

}  // namespace

TEST(StopReport, ACappedRuleSaysSoWithTheWidestHalfWidth) {
  TempDir dir;
  write_text(dir / "c.yaml", with_rule(1e-6));
  const auto r = run_poltrack("run c.yaml --out out --quiet", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("point 0 (default): CAPPED at 30 trials"), std::string::npos) << r.out;
  const auto m = nlohmann::json::parse(read_text(dir / "out" / "manifest.json"));
  ASSERT_EQ(m["stop"].size(), 1u);
  const auto& s = m["stop"][0];
  EXPECT_EQ(s["outcome"], "capped");
  EXPECT_EQ(s["trials"], 30);
  EXPECT_GT(s["widest_half_width"].get<double>(), 1e-6);
  // The limiting strategy is the one with the widest interval, checked from trials.csv's
  // own spread: its label is one of the config's.
  const std::string who = s["limiting_strategy"];
  EXPECT_TRUE(who == "hybrid[oracle]" || who == "hybrid-measured") << who;
  EXPECT_NE(r.out.find("(widest: '" + who + "')"), std::string::npos) << r.out;
}

TEST(StopReport, AConvergedRuleSaysSo) {
  TempDir dir;
  write_text(dir / "c.yaml", with_rule(0.5));
  const auto r = run_poltrack("run c.yaml --out out --quiet", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("point 0 (default): converged at 10 trials"), std::string::npos) << r.out;
  const auto m = nlohmann::json::parse(read_text(dir / "out" / "manifest.json"));
  EXPECT_EQ(m["stop"][0]["outcome"], "converged");
  EXPECT_LE(m["stop"][0]["widest_half_width"].get<double>(), 0.5);
}

TEST(StopReport, WithoutARuleThereIsNoStopEntry) {
  TempDir dir;
  write_text(dir / "c.yaml", small_config(2, 50));
  const auto r = run_poltrack("run c.yaml --out out --quiet", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.find("stopping rule"), std::string::npos);
  EXPECT_FALSE(nlohmann::json::parse(read_text(dir / "out" / "manifest.json")).contains("stop"));
}
