// `poltrack merge`: the shards of a job array merged into one store whose exports equal
// the whole run's byte for byte, and every refusal (exit 2, nothing written).
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <nlohmann/json.hpp>

#include <filesystem>

#include "app/registrations.hpp"
#include "framework/engine/runner.hpp"
#include "framework/engine/store.hpp"
#include "framework/format/results_layout.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using namespace poltrack;
using test::read_text;
using test::run_poltrack;
using test::small_config;
using test::TempDir;
using test::write_text;

namespace {

using poltrack::layout::kExports;
const char* const kTraces[] = {
    "traces/0-default/hybrid-oracle/trial_0.csv", "traces/0-default/hybrid-oracle/trial_1.csv",
    "traces/0-default/hybrid-measured/trial_0.csv", "traces/0-default/hybrid-measured/trial_1.csv"};

void expect_same_outputs(const fs::path& a, const fs::path& b) {
  for (std::string_view f : kExports) EXPECT_EQ(read_text(a / f), read_text(b / f)) << f;
  for (const char* f : kTraces) EXPECT_EQ(read_text(a / f), read_text(b / f)) << f;
}

// Shards 1..n of config.yaml in dir/s<i>, each run apart.
void run_shards(const TempDir& dir, int n, const std::string& extra = "") {
  for (int i = 1; i <= n; ++i) {
    const test::Run r =
        run_poltrack(fmt::format("run config.yaml --quiet --shard {}/{} --out s{}{}", i, n, i, extra), dir.path());
    ASSERT_EQ(r.status, 0) << r.err;
  }
}

// A refused merge (into `merged` unless args give --out): exit 2, one line that holds
// `words`, and no merged store or traces left.
void expect_refused(const TempDir& dir, const std::string& args, const std::string& words) {
  const bool out = args.find("--out") != std::string::npos;
  const test::Run r = run_poltrack("merge " + args + (out ? "" : " --out merged"), dir.path());
  EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(words), std::string::npos) << args << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir / "merged" / "results.sqlite")) << args;
  EXPECT_FALSE(fs::exists(dir / "merged" / "traces")) << args;
}

void sql(const fs::path& store, const std::string& statement) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(store.c_str(), &db), SQLITE_OK);
  EXPECT_EQ(sqlite3_exec(db, statement.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  sqlite3_close(db);
}

}  // namespace

// A 3-way split, given in any order, merges into the whole run's exports and traces.
TEST(Merge, ThreeShardsMergeIntoTheWholeRunByteForByte) {
  TempDir dir;
  write_text(dir / "config.yaml", small_config(7, 120));
  ASSERT_EQ(run_poltrack("run config.yaml --quiet --out whole", dir.path()).status, 0);
  run_shards(dir, 3);
  const test::Run m = run_poltrack("merge s2 s3 s1 --out merged", dir.path());
  ASSERT_EQ(m.status, 0) << m.err;
  EXPECT_NE(m.out.find("14 trials merged from 3 shards"), std::string::npos) << m.out;
  expect_same_outputs(dir / "whole", dir / "merged");
  const auto manifest = nlohmann::json::parse(read_text(dir / "merged" / "manifest.json"));
  EXPECT_EQ(manifest["shard"]["count"], 1);
  EXPECT_EQ(manifest["execution"]["kind"], "merge");
  ASSERT_EQ(manifest["merged_from"].size(), 3u);
  EXPECT_EQ(manifest["merged_from"][0]["folder"], "s1");
  EXPECT_EQ(manifest["merged_from"][2]["shard"]["index"], 3);
  EXPECT_EQ(manifest["trials_reused"], 14);
  EXPECT_EQ(manifest["config_identity"],
            nlohmann::json::parse(read_text(dir / "whole" / "manifest.json"))["config_identity"]);
  // The merged folder is a whole run's: run resumes it with nothing to do.
  const test::Run resume = run_poltrack("run config.yaml --quiet --out merged", dir.path());
  ASSERT_EQ(resume.status, 0) << resume.err;
  EXPECT_NE(resume.out.find("0 trials run, 14 reused"), std::string::npos) << resume.out;
  expect_same_outputs(dir / "whole", dir / "merged");
}

TEST(Merge, RefusesAMissingShardOverlapsAWholeRunAndAnotherSplit) {
  TempDir dir;
  write_text(dir / "config.yaml", small_config(4, 60));
  run_shards(dir, 3);
  expect_refused(dir, "s1 s3", "shard 2/3 is missing");
  expect_refused(dir, "s1", "shards 2/3 and 3/3 are missing");
  fs::copy(dir / "s1", dir / "s1-again", fs::copy_options::recursive);
  expect_refused(dir, "s1 s2 s3 s1-again", "s1 and s1-again both hold shard 1/3: they overlap");
  expect_refused(dir, "s1 s2 s3 s3", "s3 is given twice");
  ASSERT_EQ(run_poltrack("run config.yaml --quiet --out whole", dir.path()).status, 0);
  expect_refused(dir, "s1 s2 s3 whole", "whole holds a whole run, not a shard");
  ASSERT_EQ(run_poltrack("run config.yaml --quiet --shard 1/2 --out half", dir.path()).status, 0);
  expect_refused(dir, "s1 s2 s3 half", "shards of different splits do not merge");
  expect_refused(dir, "s1 s2 nowhere", "nowhere: no results store");
  expect_refused(dir, "s1 s2 s3 --out s2", "is the folder of shard 2/3");
}

TEST(Merge, RefusesShardsOfAnotherConfigurationSettingsOrBuild) {
  TempDir dir;
  write_text(dir / "config.yaml", small_config(4, 60));
  run_shards(dir, 2);
  write_text(dir / "other" / "config.yaml", small_config(4, 80));
  ASSERT_EQ(run_poltrack("run config.yaml --quiet --shard 2/2 --out ../o2", dir / "other").status, 0);
  expect_refused(dir, "s1 o2", "holds a shard of another configuration than s1");
  ASSERT_EQ(run_poltrack("run config.yaml --quiet --trials 6 --shard 2/2 --out t2", dir.path()).status, 0);
  expect_refused(dir, "s1 t2", "run with other settings");
  fs::copy(dir / "s2", dir / "b2", fs::copy_options::recursive);
  sql(dir / "b2" / "results.sqlite", "UPDATE experiment SET code_revision = 'abc123'");
  expect_refused(dir, "s1 b2", "b2 was written by another poltrack build (revision abc123");
  // The configuration is read from the store, not from the file: editing it changes nothing.
  write_text(dir / "config.yaml", small_config(4, 90));
  const test::Run m = run_poltrack("merge s1 s2 --out merged", dir.path());
  ASSERT_EQ(m.status, 0) << m.err;
  EXPECT_NE(m.out.find("8 trials merged from 2 shards"), std::string::npos) << m.out;
}

// A shard that lacks trials or traces is refused with the command that finishes it, and
// a merge that fails on a later shard leaves nothing of the earlier ones behind.
TEST(Merge, RefusesAnUnfinishedShardAndLeavesNoHalfMergedOutput) {
  TempDir dir;
  write_text(dir / "config.yaml", small_config(4, 60));
  run_shards(dir, 3);
  fs::remove(dir / "s2" / "traces/0-default/hybrid-measured/trial_1.csv");
  expect_refused(dir, "s1 s2 s3", "s2 holds an unfinished shard 2/3: 2 of its 2 trials, 1 trace(s) missing");
  expect_refused(dir, "s1 s2 s3", "--shard 2/3 --out s2` (it resumes)");
  ASSERT_EQ(run_poltrack("run config.yaml --quiet --shard 2/3 --out s2", dir.path()).status, 0);
  // Shard 3 with one of its two trials: a store committed by hand, as a killed run leaves it.
  const Registry reg = make_registry();
  const ExperimentConfig cfg = load_experiment((dir / "config.yaml").string(), reg);
  fs::remove_all(dir / "s3");
  {
    ResultStore store(dir / "s3", cfg, false, Shard{3, 3});
    store.commit({run_trial(cfg, {0, 0, 2})});
  }
  expect_refused(dir, "s1 s2 s3", "s3 holds an unfinished shard 3/3: 1 of its 2 trials");
  EXPECT_FALSE(fs::exists(dir / "merged"));
  // Refused with --force into a folder holding a store: the store stays as it was.
  ASSERT_EQ(run_poltrack("run config.yaml --quiet --out whole", dir.path()).status, 0);
  const std::string before = read_text(dir / "whole" / "trials.csv");
  expect_refused(dir, "s1 s2 s3 --out whole --force", "s3 holds an unfinished shard 3/3");
  const test::Run kept = run_poltrack("run config.yaml --quiet --out whole", dir.path());
  EXPECT_NE(kept.out.find("0 trials run, 8 reused"), std::string::npos) << kept.out;
  EXPECT_EQ(read_text(dir / "whole" / "trials.csv"), before);
  // The shard resumes: its missing trial runs, the stored one is reused.
  const test::Run resumed = run_poltrack("run config.yaml --quiet --shard 3/3 --out s3", dir.path());
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("1 trials run, 1 reused"), std::string::npos) << resumed.out;
  // merge into a folder that holds a store: refused without --force.
  const test::Run held = run_poltrack("merge s1 s2 s3 --out whole", dir.path());
  EXPECT_EQ(held.status, 2);
  EXPECT_NE(held.err.find("already holds a results store"), std::string::npos) << held.err;
  const test::Run forced = run_poltrack("merge s1 s2 s3 --out whole --force", dir.path());
  ASSERT_EQ(forced.status, 0) << forced.err;
  EXPECT_NE(forced.out.find("8 trials merged"), std::string::npos) << forced.out;
}

// Shards resumed with more trials (or other traces) merge as their latest run: each
// store's header follows the run that last wrote it.
TEST(Merge, ShardsExtendedWithMoreTrialsMergeAsTheirLatestRun) {
  TempDir dir;
  write_text(dir / "config.yaml", small_config(4, 60));
  run_shards(dir, 2);
  run_shards(dir, 2, " --trials 7");
  ASSERT_EQ(run_poltrack("run config.yaml --quiet --trials 7 --out whole", dir.path()).status, 0);
  const test::Run m = run_poltrack("merge s1 s2 --out merged", dir.path());
  ASSERT_EQ(m.status, 0) << m.err;
  EXPECT_NE(m.out.find("14 trials merged from 2 shards"), std::string::npos) << m.out;
  expect_same_outputs(dir / "whole", dir / "merged");
}
