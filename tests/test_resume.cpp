// The results store under a killed process: a run stopped by SIGKILL and run
// again with the same command ends with outputs identical to an uninterrupted run.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>

#include <fcntl.h>

#include <chrono>
#include <thread>

#include "tests/test_support.hpp"

using namespace poltrack::test;
namespace fs = std::filesystem;

namespace {

std::string long_config(int trials) { return small_config(trials, 1000); }

}  // namespace

// Speed-independent: the run is killed once its store holds 50 trials, however long
// that takes; a machine fast enough to finish first gets ten times the trials.
TEST(Resume, KilledRunResumesToIdenticalOutputs) {
  TempDir dir;
  const fs::path killed = dir / "killed", whole = dir / "whole";
  const std::string cfg = (dir / "long.yaml").string();
  int trials = 400;
  bool was_killed = false;
  long long at_kill = 0;
  for (int attempt = 0; attempt < 3 && !was_killed; ++attempt, trials *= 10) {
    fs::remove_all(killed);
    write_text(dir / "long.yaml", long_config(trials));
    const pid_t pid = spawn_poltrack({"run", cfg, "--out", killed.string(), "--threads", "1"}, dir / "log");
    int status = 0;
    pid_t done = 0;
    while (stored_trials(killed / "results.sqlite") < 50 && (done = ::waitpid(pid, &status, WNOHANG)) == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (done == pid) continue;  // finished (or failed) before 50 trials were seen: longer
    ASSERT_EQ(::kill(pid, SIGKILL), 0);
    ::waitpid(pid, &status, 0);
    was_killed = WIFSIGNALED(status);
    at_kill = stored_trials(killed / "results.sqlite");
  }
  ASSERT_TRUE(was_killed) << "every run finished before it could be killed: " << read_text(dir / "log");
  trials /= 10;
  EXPECT_GE(at_kill, 50);
  EXPECT_LT(at_kill, 2 * trials);
  EXPECT_FALSE(fs::exists(killed / "summary.csv")) << "outputs are exported at the end only";

  const poltrack::test::Run resumed =
      run_poltrack("run '" + cfg + "' --out '" + killed.string() + "' --threads 2", dir.path());
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("reused from the store"), std::string::npos);
  EXPECT_EQ(resumed.out.find(" 0 reused"), std::string::npos) << resumed.out;
  EXPECT_TRUE(resumed.err.empty()) << "no progress bar when stderr is not a terminal: " << resumed.err;

  const poltrack::test::Run uninterrupted =
      run_poltrack("run '" + cfg + "' --out '" + whole.string() + "'", dir.path());
  ASSERT_EQ(uninterrupted.status, 0) << uninterrupted.err;
  for (const char* f : {"summary.csv", "comparison.csv", "trials.csv", "traces/0-default/hybrid-oracle/trial_0.csv",
                        "traces/0-default/hybrid-measured/trial_1.csv"})
    EXPECT_EQ(read_text(killed / f), read_text(whole / f)) << f;
  EXPECT_EQ(stored_trials(killed / "results.sqlite"), 2 * trials);
}

TEST(Resume, AnotherConfigurationIsRefusedAndForceReplacesIt) {
  TempDir dir;
  write_text(dir / "a.yaml", small_config(2, 50));
  std::string other = small_config(2, 50);
  other.replace(other.find("seed: 7"), 7, "seed: 8");
  write_text(dir / "b.yaml", other);
  const std::string out = (dir / "out").string();
  ASSERT_EQ(run_poltrack("run a.yaml --out '" + out + "'", dir.path()).status, 0);
  const std::string before = read_text(dir / "out" / "trials.csv");

  const poltrack::test::Run refused = run_poltrack("run b.yaml --out '" + out + "'", dir.path());
  EXPECT_EQ(refused.status, 2);
  EXPECT_NE(refused.err.find("another configuration"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("--force"), std::string::npos) << refused.err;
  EXPECT_EQ(read_text(dir / "out" / "trials.csv"), before) << "nothing stored is lost";

  const poltrack::test::Run forced = run_poltrack("run b.yaml --force --out '" + out + "'", dir.path());
  ASSERT_EQ(forced.status, 0) << forced.err;
  EXPECT_NE(read_text(dir / "out" / "trials.csv"), before);
  EXPECT_EQ(stored_trials(dir / "out" / "results.sqlite"), 4);
}

TEST(Resume, MoreTrialsExtendTheStore) {
  TempDir dir;
  write_text(dir / "a.yaml", small_config(2, 50));
  const std::string out = (dir / "out").string();
  ASSERT_EQ(run_poltrack("run a.yaml --out '" + out + "'", dir.path()).status, 0);
  const poltrack::test::Run more = run_poltrack("run a.yaml --trials 5 --out '" + out + "'", dir.path());
  ASSERT_EQ(more.status, 0) << more.err;
  EXPECT_NE(more.out.find("6 trials run, 4 reused"), std::string::npos) << more.out;
  EXPECT_EQ(stored_trials(dir / "out" / "results.sqlite"), 10);
}

TEST(Resume, StoreOfAnotherBuildIsRefused) {
  TempDir dir;
  write_text(dir / "a.yaml", small_config(2, 50));
  const std::string out = (dir / "out").string();
  ASSERT_EQ(run_poltrack("run a.yaml --out '" + out + "'", dir.path()).status, 0);
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "out" / "results.sqlite").c_str(), &h), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(h, "UPDATE experiment SET code_revision = 'an-older-build'", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(h);
  const poltrack::test::Run r = run_poltrack("run a.yaml --out '" + out + "'", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("another poltrack build"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("an-older-build"), std::string::npos) << r.err;
}
