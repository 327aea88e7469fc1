// Job-array shards (`poltrack run --shard I/N`): a partition of the work list whose
// shards hold exactly the whole run's trials, row for row, and the refusals.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <random>
#include <sstream>

#include "app/registrations.hpp"
#include "framework/core/error.hpp"
#include "framework/engine/run_cost.hpp"
#include "framework/engine/runner.hpp"
#include "tests/test_support.hpp"

#include <sqlite3.h>

namespace fs = std::filesystem;
using namespace poltrack;
using test::read_text;
using test::run_poltrack;
using test::small_config;
using test::TempDir;
using test::write_text;

namespace {

// trials.csv's rows by (strategy, trial), the header apart.
std::map<std::pair<std::string, std::string>, std::string> rows_of(const fs::path& file) {
  std::istringstream in(read_text(file));
  std::string header, line;
  std::getline(in, header);
  std::vector<std::string> names;
  for (std::istringstream h(header); std::getline(h, line, ',');) names.push_back(line);
  const auto col = [&](const std::string& n) { return std::find(names.begin(), names.end(), n) - names.begin(); };
  const auto strategy = col("strategy"), trial = col("trial");
  std::map<std::pair<std::string, std::string>, std::string> out;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    for (std::istringstream r(line); std::getline(r, header, ',');) f.push_back(header);
    out[{f.at(static_cast<std::size_t>(strategy)), f.at(static_cast<std::size_t>(trial))}] = line;
  }
  return out;
}

}  // namespace

TEST(Shard, ParsesIOfNAndRefusesAnythingElse) {
  EXPECT_EQ(parse_shard("1/1"), (Shard{1, 1}));
  EXPECT_EQ(parse_shard("2/3"), (Shard{2, 3}));
  EXPECT_EQ(parse_shard("1000000/1000000"), (Shard{1000000, 1000000}));
  for (const char* bad : {"", "1", "/", "0/3", "4/3", "1/0", "-1/3", "1/-3", "a/3", "1/b", "1/3x", " 1/3", "1/2/3",
                          "1/1000001", "99999999999999999999/1"}) {
    try {
      parse_shard(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_EQ(e.category(), ErrorCategory::bad_input) << bad;
      EXPECT_NE(std::string(e.what()).find(std::string("'") + bad + "'"), std::string::npos) << e.what();
    }
  }
}

// Every key is in exactly one of the N shards, and a trial's strategies stay together.
TEST(Shard, TheShardsPartitionTheKeys) {
  std::mt19937_64 g(5);
  for (const std::int64_t n : {1, 2, 3, 7, 1000}) {
    for (int rep = 0; rep < 2000; ++rep) {
      const TrialKey k{static_cast<std::int32_t>(g() % 5), static_cast<std::int32_t>(g() % 4),
                       static_cast<std::int64_t>(g() % 1000000000)};
      int holders = 0;
      std::int64_t holder = 0;
      for (std::int64_t i = 1; i <= std::min<std::int64_t>(n, 8); ++i) holders += Shard{i, n}.holds(k);
      if (n <= 8) {
        ASSERT_EQ(holders, 1) << n;
      }
      holder = k.trial % n + 1;
      EXPECT_TRUE((Shard{holder, n}.holds(k)));
      EXPECT_TRUE((Shard{holder, n}.holds(TrialKey{k.point, k.strategy + 1, k.trial})));
    }
  }
  EXPECT_TRUE(Shard{}.whole());
}

// Three shards of a run hold its trials row for row, none twice; the traced trial is in
// its shard alone; each manifest names its shard.
TEST(CliShard, ThreeShardsHoldTheWholeRunsTrialsRowForRow) {
  TempDir dir;
  write_text(dir / "config.yaml", small_config(5, 120));
  const test::Run whole = run_poltrack("run config.yaml --quiet --out whole", dir.path());
  ASSERT_EQ(whole.status, 0) << whole.err;
  const auto all = rows_of(dir / "whole" / "trials.csv");
  ASSERT_EQ(all.size(), 10u);
  std::map<std::pair<std::string, std::string>, std::string> joined;
  for (int i = 1; i <= 3; ++i) {
    const std::string out = "shard" + std::to_string(i);
    const test::Run r =
        run_poltrack("run config.yaml --quiet --shard " + std::to_string(i) + "/3 --out " + out, dir.path());
    ASSERT_EQ(r.status, 0) << r.err;
    for (const auto& [key, row] : rows_of(dir / out / "trials.csv")) {
      EXPECT_EQ(std::stoll(key.second) % 3, i - 1) << out << " holds trial " << key.second;
      EXPECT_TRUE(joined.emplace(key, row).second) << "trial " << key.second << " twice";
    }
    const auto m = nlohmann::json::parse(read_text(dir / out / "manifest.json"));
    EXPECT_EQ(m["shard"]["index"], i);
    EXPECT_EQ(m["shard"]["count"], 3);
    // traces: [0, 1] — trial 0 in shard 1, trial 1 in shard 2
    EXPECT_EQ(fs::exists(dir / out / "traces/0-default/hybrid-measured/trial_0.csv"), i == 1) << out;
    EXPECT_EQ(fs::exists(dir / out / "traces/0-default/hybrid-measured/trial_1.csv"), i == 2) << out;
  }
  EXPECT_EQ(joined, all);
}

TEST(CliShard, RefusesABadShardAStoppingRuleAndAnotherShardsFolder) {
  TempDir dir;
  write_text(dir / "config.yaml", small_config(2, 60));
  const test::Run bad = run_poltrack("run config.yaml --quiet --shard 4/3 --out x", dir.path());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--shard '4/3'"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "x"));

  write_text(dir / "stop.yaml",
             small_config(2, 60) + "stop: {metric: chord_mean, half_width: 0.001, batch: 2, max_trials: 6}\n");
  const test::Run stop = run_poltrack("run stop.yaml --quiet --shard 1/2 --out y", dir.path());
  EXPECT_EQ(stop.status, 2);
  EXPECT_NE(stop.err.find("stopping rule"), std::string::npos) << stop.err;
  EXPECT_FALSE(fs::exists(dir / "y"));

  ASSERT_EQ(run_poltrack("run config.yaml --quiet --shard 1/2 --out z", dir.path()).status, 0);
  const std::string before = read_text(dir / "z" / "trials.csv");
  const test::Run other = run_poltrack("run config.yaml --quiet --shard 2/2 --out z", dir.path());
  EXPECT_EQ(other.status, 2);
  EXPECT_NE(other.err.find("holds the results of shard 1/2"), std::string::npos) << other.err;
  EXPECT_EQ(read_text(dir / "z" / "trials.csv"), before) << "nothing already stored is lost";
  const test::Run whole = run_poltrack("run config.yaml --quiet --out z", dir.path());
  EXPECT_EQ(whole.status, 2);
  EXPECT_NE(whole.err.find("this run is the whole work list"), std::string::npos) << whole.err;
}

// A shard's cost is its share: the indices below the trial count that are I - 1 modulo N.
TEST(Shard, TheCostEstimateCountsTheShardsTrials) {
  const Registry reg = make_registry();
  const ExperimentConfig cfg = parse_experiment(small_config(5, 100), "small.yaml", reg);
  EXPECT_EQ(estimate_cost(cfg, 1).trials, 2 * 5);
  EXPECT_EQ(estimate_cost(cfg, 1, Shard{1, 3}).trials, 2 * 2);  // trials 0, 3
  EXPECT_EQ(estimate_cost(cfg, 1, Shard{2, 3}).trials, 2 * 2);  // 1, 4
  EXPECT_EQ(estimate_cost(cfg, 1, Shard{3, 3}).trials, 2 * 1);  // 2
  EXPECT_EQ(estimate_cost(cfg, 1, Shard{7, 10}).trials, 0);
  EXPECT_EQ(estimate_cost(cfg, 1, Shard{2, 3}).traced_trials, 2 * 1);  // traces: [0, 1]
}

// A shard beyond the trial count runs nothing and still writes its (empty) exports.
TEST(CliShard, AShardWithoutTrialsWritesEmptyExports) {
  TempDir dir;
  write_text(dir / "config.yaml", small_config(5, 60));
  const test::Run r = run_poltrack("run config.yaml --quiet --shard 7/10 --out e", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(rows_of(dir / "e" / "trials.csv").empty());
  EXPECT_TRUE(fs::exists(dir / "e" / "summary.csv"));
}

// A store of an older schema is refused as such (exit 2), before its columns are read.
TEST(CliShard, AStoreOfTheFormerSchemaIsRefusedAsSuch) {
  TempDir dir;
  write_text(dir / "config.yaml", small_config(1, 60));
  ASSERT_EQ(run_poltrack("run config.yaml --quiet --out old", dir.path()).status, 0);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "old" / "results.sqlite").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db,
                         "ALTER TABLE experiment DROP COLUMN shard_index; ALTER TABLE experiment DROP COLUMN "
                         "shard_count; UPDATE experiment SET schema_version = 5",
                         nullptr, nullptr, nullptr),
            SQLITE_OK)
      << sqlite3_errmsg(db);
  sqlite3_close(db);
  const test::Run again = run_poltrack("run config.yaml --quiet --out old", dir.path());
  EXPECT_EQ(again.status, 2) << again.err;
  EXPECT_NE(again.err.find("store schema 5, this is 8"), std::string::npos) << again.err;
  const test::Run empty = run_poltrack("run config.yaml --quiet --shard '' --out x", dir.path());
  EXPECT_EQ(empty.status, 2);
  EXPECT_NE(empty.err.find("--shard ''"), std::string::npos) << empty.err;
}
