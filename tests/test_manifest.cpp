// The manifest as one record (format/manifest.hpp): what report writes is what render
// reads, field for field; a foreign or damaged manifest is read as far as it goes or
// refused with the file named; a strategy's own sweep is data, not a spelling of labels.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "framework/core/error.hpp"
#include "framework/format/manifest.hpp"
#include "framework/format/names.hpp"
#include "tests/test_support.hpp"

namespace {

using nlohmann::json;
using poltrack::Manifest;
using poltrack::ManifestStrategy;

// A manifest whose every field differs from its default.
Manifest full_manifest() {
  Manifest m;
  m.experiment = "e";
  m.config_file = "experiments/e.yaml";
  m.config_hash = "0123456789abcdef";
  m.config_identity = "fedcba9876543210";
  m.config = {{"axes", {"drift.speed", "h.eps"}},
              {"points",
               {{{"variant", "v"},
                 {"period_s", 2e-6},
                 {"axes", {{"drift.speed", "1000"}}},
                 {"strategies", {{{"label", "h[eps=0.05]"}, {"eps", 0.05}}, {{"label", "sgd"}}}}}}}};
  m.seed = 9007199254740991ULL;
  m.git_revision = "abc";
  m.command_line = "poltrack run e.yaml";
  m.host = "h";
  m.start_utc = "2026-12-25T00:00:00Z";
  m.end_utc = "2026-12-25T00:00:01Z";
  m.wall_seconds = 1.25;
  m.threads = 2;
  m.shard = {2, 3};
  m.execution = {"mpi", 2, {2, 1}, {"a", "b"}};
  m.merged_from = {{"s1", {1, 3}}, {"s2", {2, 3}}};
  m.trials_run = 7;
  m.trials_reused = 5;
  m.warnings = {"a warning"};
  m.compiler = "g++ 12.2.0";
  m.cpu = {"cpu", 2};
  m.libraries = {{"fmt", "9.1.0"}};
  ManifestStrategy s{0, "v", "h[eps=0.05]", "hybrid", false, 10, 1.5e6, "h", {{"h.eps", "0.05", "eps"}}};
  m.strategies = {s, {0, "v", "sgd", "sgd", true, 10, 2.5e6, "sgd", {}}};
  m.metrics = {{"chord_mean", {"1", "mean chord", ""}}};
  m.properties = {{"drift_breakdown", {"rad/s", "speed", "drift_censored"}}};
  m.stop = std::vector<poltrack::ManifestStop>{{0, "v", 40, "capped", "chord_mean", 0.01, 0.02, "sgd"},
                                               {1, "w", 20, "converged", "chord_mean", 0.01, std::nullopt, "h"}};
  m.axis_units = {{"drift.speed", "rad/s"}, {"h.eps", ""}};
  m.axis_scales = {{"drift.speed", "log"}, {"h.eps", "list"}};
  m.files = {"summary.csv", "traces/0-v/sgd/trial_0.csv"};
  return m;
}

TEST(Manifest, EveryFieldSurvivesTheRoundTrip) {
  const Manifest m = full_manifest();
  EXPECT_EQ(poltrack::manifest_from_json(poltrack::to_json(m), "m.json"), m);
  EXPECT_EQ(poltrack::parse_manifest(poltrack::to_json(m).dump(2), "m.json"), m);
  // Each field on its own: one changed field is one changed manifest.
  Manifest other = m;
  other.strategies[0].sweep[0].param = "mu";
  EXPECT_NE(poltrack::manifest_from_json(poltrack::to_json(other), "m.json"), m);
  other = m;
  other.stop->back().widest_half_width = 0.5;
  EXPECT_NE(poltrack::manifest_from_json(poltrack::to_json(other), "m.json"), m);
}

TEST(Manifest, AnEmptyManifestReadsAsTheDefaults) {
  const Manifest empty = poltrack::manifest_from_json(json{{"files", json::array()}}, "m.json");
  EXPECT_EQ(empty, Manifest{});
  EXPECT_FALSE(empty.stop);
  EXPECT_TRUE(empty.points().empty());
  EXPECT_FALSE(empty.period_s(0));
}

TEST(Manifest, WhatRenderReadsComesFromTheConfiguration) {
  const Manifest m = full_manifest();
  EXPECT_EQ(m.axes(), (std::vector<std::string>{"drift.speed", "h.eps"}));
  const auto points = m.points();
  ASSERT_EQ(points.size(), 1u);
  EXPECT_EQ(points[0].variant, "v");
  EXPECT_EQ(points[0].period_s, 2e-6);
  ASSERT_EQ(points[0].axes.size(), 1u);
  EXPECT_EQ(points[0].axes[0].axis, "drift.speed");
  EXPECT_EQ(points[0].axes[0].value, "1000");
  ASSERT_EQ(points[0].switch_thresholds.size(), 2u);
  EXPECT_EQ(points[0].switch_thresholds[0].second, 0.05);
  EXPECT_FALSE(points[0].switch_thresholds[1].second);
  EXPECT_EQ(m.period_s(0), 2e-6);
  EXPECT_FALSE(m.period_s(1));
  EXPECT_TRUE(m.lists("summary.csv"));
  EXPECT_FALSE(m.lists("trials.csv"));
  ASSERT_NE(m.strategy(0, "sgd"), nullptr);
  EXPECT_EQ(m.strategy(0, "sgd")->periods_per_s, 2.5e6);
  EXPECT_EQ(m.strategy(1, "sgd"), nullptr);
  // A hand-written manifest's period: the point's `period`, else the configuration's.
  Manifest hand;
  hand.config = {{"period", 3e-6}, {"points", {{{"period", 4e-6}}, json::object()}}};
  EXPECT_EQ(hand.period_s(0), 4e-6);
  EXPECT_EQ(hand.period_s(1), 3e-6);
  EXPECT_EQ(hand.period_s(7), 3e-6);
  hand.config = {{"points", {{{"period_s", -1.0}}}}};
  EXPECT_FALSE(hand.period_s(0));
}

TEST(Manifest, AFieldOfAnotherTypeKeepsItsDefault) {
  json j = poltrack::to_json(full_manifest());
  j["seed"] = "seven";
  j["threads"] = 1e300;
  j["trials_run"] = -1.5;
  j["cpu"]["logical_cores"] = -3;
  j["execution"]["threads_per_process"] = {1, "x", 99999999999LL, 4};
  j["strategies"][0]["oracle"] = 1;
  j["strategies"][1] = "not an object";
  j["metrics"]["chord_mean"] = 3;
  j["axis_units"]["h.eps"] = 5;
  j["files"].push_back(7);
  const Manifest m = poltrack::manifest_from_json(j, "m.json");
  EXPECT_EQ(m.seed, 0u);
  EXPECT_EQ(m.threads, 0);
  EXPECT_EQ(m.trials_run, 0);
  EXPECT_EQ(m.cpu.logical_cores, 0u);
  EXPECT_EQ(m.execution.threads_per_process, (std::vector<int>{1, 4}));
  ASSERT_EQ(m.strategies.size(), 1u);
  EXPECT_FALSE(m.strategies[0].oracle);
  EXPECT_EQ(m.metrics.count("chord_mean"), 0u);
  EXPECT_EQ(m.axis_units.count("h.eps"), 0u);
  EXPECT_EQ(m.files, full_manifest().files);
}

TEST(Manifest, WhatIsNoManifestIsRefusedWithItsFileNamed) {
  for (const std::string text : {"", "{", "[]", "3", "{}", R"({"files": 3})", R"({"files": {"a": 1}})"}) {
    try {
      poltrack::parse_manifest(text, "dir/manifest.json");
      ADD_FAILURE() << "read: " << text;
    } catch (const poltrack::Error& e) {
      EXPECT_EQ(e.category(), poltrack::ErrorCategory::bad_input);
      EXPECT_EQ(std::string(e.what()).rfind("dir/manifest.json: ", 0), 0u) << e.what();
    }
  }
}

TEST(Manifest, AStrategysOwnSweepNamesItsLines) {
  // Two swept parameters of an oracle strategy: the label keeps "[oracle]" in its base.
  const ManifestStrategy s{0,        "v",         "h[oracle][eps=0.05][dd=0.2]",
                           "hybrid", true,        1,
                           0,        "h[oracle]", {{"h.eps", "0.05", "eps"}, {"h.dd", "0.2", "dd"}}};
  EXPECT_TRUE(s.sweeps("h.eps"));
  EXPECT_FALSE(s.sweeps("drift.speed"));
  EXPECT_EQ(s.label_without("h.eps"), "h[oracle][dd=0.2]");
  EXPECT_EQ(s.label_without("h.dd"), "h[oracle][eps=0.05]");
  EXPECT_EQ(s.label_without("drift.speed"), s.label);
  EXPECT_EQ(poltrack::swept_label("h", {}), "h");
  EXPECT_EQ(poltrack::strategy_axis("h", "eps"), "h.eps");
}

// What a real run writes: each strategy's label is its base and its own sweep values by
// the one rule (format/names.hpp), its axes are the configuration's.
TEST(Manifest, ARunsStrategiesCarryTheirSweepAsData) {
  poltrack::test::TempDir dir;
  std::string cfg = poltrack::test::small_config(2, 60);
  const std::string line = "  - {strategy: hybrid, gradient: oracle, eps: 0.1}\n";
  cfg.replace(cfg.find(line), line.size(),
              "  - {strategy: hybrid, label: h, gradient: oracle, eps: [0.05, 0.2], dd: [0.1, 0.3]}\n");
  poltrack::test::write_text(dir / "c.yaml", cfg);
  const auto run = poltrack::test::run_poltrack("run c.yaml --out out --quiet", dir.path());
  ASSERT_EQ(run.status, 0) << run.err;
  const Manifest m =
      poltrack::parse_manifest(poltrack::test::read_text(dir / "out" / "manifest.json"), "manifest.json");
  EXPECT_EQ(m.axes(), (std::vector<std::string>{"h.eps", "h.dd"}));
  std::vector<std::string> labels;
  for (const ManifestStrategy& s : m.strategies) {
    std::vector<std::pair<std::string, std::string>> values;
    for (const auto& v : s.sweep) {
      EXPECT_EQ(v.axis, poltrack::strategy_axis(s.base, v.param));
      values.emplace_back(v.param, v.value);
    }
    EXPECT_EQ(s.label, poltrack::swept_label(s.base, values));
    labels.push_back(s.label);
  }
  EXPECT_EQ(labels, (std::vector<std::string>{"h[eps=0.05][dd=0.1]", "h[eps=0.05][dd=0.3]", "h[eps=0.2][dd=0.1]",
                                              "h[eps=0.2][dd=0.3]", "hybrid-measured"}));
  EXPECT_EQ(m.strategy(0, "h[eps=0.2][dd=0.3]")->label_without("h.eps"), "h[dd=0.3]");
  EXPECT_TRUE(m.strategy(0, "hybrid-measured")->sweep.empty());
}

}  // namespace
