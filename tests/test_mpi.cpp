// `poltrack run` under mpirun (framework/engine/mpi/): the outputs of 1, 2 and 3 ranks
// equal the single process's byte for byte, with and without a stopping rule and in a
// shard; a killed run resumes; a rank whose trial fails, or that dies, stops the run
// with a clear error and leaves a store that passes its checks and resumes. Built when
// CMake finds MPI. mpirun is told what Open MPI needs here: to run as root, more ranks
// than cores, and no single-copy transfers (a container without ptrace rights).
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "framework/format/file_names.hpp"
#include "framework/format/results_layout.hpp"
#include "tests/test_support.hpp"

extern char** environ;

namespace fs = std::filesystem;
using poltrack::test::kSanitized;
using poltrack::test::read_text;
using poltrack::test::run_poltrack;
using poltrack::test::small_config;
using poltrack::test::stored_trials;
using poltrack::test::TempDir;
using poltrack::test::write_text;

namespace {

using poltrack::layout::kExports;

const std::vector<std::string> kMpirunOptions{"--allow-run-as-root", "--oversubscribe", "--mca",
                                              "btl_vader_single_copy_mechanism", "none"};

poltrack::test::Run run_mpi(int ranks, const std::string& args, const fs::path& cwd) {
  std::string options;
  for (const auto& o : kMpirunOptions) options += " " + o;
  return poltrack::test::run_command(
      fmt::format("'{}'{} -np {} '{}' {}", POLTRACK_MPIEXEC, options, ranks, POLTRACK_BINARY, args), cwd);
}

void expect_same_outputs(const fs::path& a, const fs::path& b) {
  for (std::string_view f : kExports) EXPECT_EQ(read_text(a / f), read_text(b / f)) << b << " " << f;
  for (const char* label : {"hybrid[oracle]", "hybrid-measured"})
    for (int k : {0, 1}) {
      const std::string t = fmt::format("traces/0-default/{}/trial_{}.csv", poltrack::file_safe(label), k);
      EXPECT_EQ(read_text(a / t), read_text(b / t)) << b << " " << t;
    }
}

// small_config with a third strategy, which fails on rank 1 after its first `after` trials.
// Rank 1's first two chunks are dealt before rank 0 takes any (framework/engine/mpi/rank_zero.cpp):
// of 12 trials x 3 strategies with 2 ranks of one thread, keys [0, 6) and [6, 11), which
// hold the fail_on_rank trials 0, 1 and 2, so `after` up to 2 fails on rank 1 however
// the machine schedules the ranks.
std::string failing_config(const std::string& how, int after) {
  return small_config(12, 300) +
         fmt::format("  - {{strategy: fail_on_rank, rank: 1, after: {}, how: {}}}\nplugins: ['{}']\n", after, how,
                     POLTRACK_TEST_PLUGIN_RANK_FAILURE);
}

// After a failed run: the store passes its checks, and the run without the failing rank
// (one process: the plugin fails only on rank 1) resumes it to the single process's outputs.
void expect_consistent_and_resumable(const TempDir& dir, const std::string& folder) {
  const auto repair = run_poltrack("repair " + folder, dir.path());
  EXPECT_EQ(repair.status, 0) << repair.err;
  EXPECT_NE(repair.out.find("passes its checks"), std::string::npos) << repair.out;
  const auto again = run_poltrack("run config.yaml --quiet --out " + folder, dir.path());
  ASSERT_EQ(again.status, 0) << again.err;
  ASSERT_EQ(run_poltrack("run config.yaml --quiet --out whole", dir.path()).status, 0);
  for (std::string_view f : kExports) EXPECT_EQ(read_text(dir / "whole" / f), read_text(dir / folder / f)) << f;
}

}  // namespace

TEST(Mpi, OneTwoAndThreeRanksWriteTheSingleProcessesOutputs) {
  TempDir dir;
  write_text(dir / "config.yaml", small_config(9, 150));
  ASSERT_EQ(run_poltrack("run config.yaml --quiet --out whole", dir.path()).status, 0);
  for (const int ranks : {1, 2, 3}) {
    const auto r = run_mpi(ranks, fmt::format("run config.yaml --quiet --threads 1 --out np{}", ranks), dir.path());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("18 trials run, 0 reused"), std::string::npos) << r.out;
    expect_same_outputs(dir / "whole", dir / fmt::format("np{}", ranks));
    const auto m = nlohmann::json::parse(read_text(dir / fmt::format("np{}/manifest.json", ranks)));
    EXPECT_EQ(m["execution"]["kind"], "mpi");
    EXPECT_EQ(m["execution"]["processes"], ranks);
    EXPECT_EQ(m["execution"]["threads_per_process"], nlohmann::json(std::vector<int>(ranks, 1)));
    EXPECT_EQ(m["execution"]["hosts"].size(), static_cast<std::size_t>(ranks));
  }
}

TEST(Mpi, TheStoppingRuleIsDecidedOnRankZeroAsInOneProcess) {
  TempDir dir;
  write_text(dir / "config.yaml",
             small_config(4, 150) + "stop: {metric: chord_mean, half_width: 0.0001, batch: 3, max_trials: 10}\n");
  ASSERT_EQ(run_poltrack("run config.yaml --quiet --out whole", dir.path()).status, 0);
  const auto r = run_mpi(3, "run config.yaml --quiet --threads 1 --out mpi", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("20 trials run"), std::string::npos) << r.out;  // capped at 10 a strategy
  expect_same_outputs(dir / "whole", dir / "mpi");
}

// A shard runs under mpirun too, and merges with one run without.
TEST(Mpi, AShardUnderMpirunMergesWithAPlainShard) {
  TempDir dir;
  write_text(dir / "config.yaml", small_config(6, 150));
  ASSERT_EQ(run_poltrack("run config.yaml --quiet --out whole", dir.path()).status, 0);
  const auto one = run_mpi(2, "run config.yaml --quiet --threads 1 --shard 1/2 --out s1", dir.path());
  ASSERT_EQ(one.status, 0) << one.err;
  ASSERT_EQ(run_poltrack("run config.yaml --quiet --shard 2/2 --out s2", dir.path()).status, 0);
  const auto merged = run_poltrack("merge s1 s2 --out merged", dir.path());
  ASSERT_EQ(merged.status, 0) << merged.err;
  expect_same_outputs(dir / "whole", dir / "merged");
}

// Starts mpirun with 2 ranks on `config` into `out`, waits until the store holds at
// least `at_least` trials, sends `signal` to rank 0 (whose pid the results folder's lock
// file holds) and returns mpirun's wait status and stderr.
std::pair<int, std::string> stop_rank_zero(const fs::path& dir, const std::string& out, std::int64_t at_least,
                                           int signal, bool to_mpirun = false) {
  const std::string err = (dir / "stderr").string(), config = (dir / "config.yaml").string(),
                    folder = (dir / out).string();
  std::vector<std::string> args{POLTRACK_MPIEXEC};
  args.insert(args.end(), kMpirunOptions.begin(), kMpirunOptions.end());
  for (const char* a :
       {"-np", "2", POLTRACK_BINARY, "run", config.c_str(), "--quiet", "--threads", "1", "--out", folder.c_str()})
    args.emplace_back(a);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&files, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &files, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&files);
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  int status = 0;
  while (stored_trials(dir / out / "results.sqlite") < at_least && std::chrono::steady_clock::now() < give_up) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      ADD_FAILURE() << "mpirun ended before it was stopped: " << read_text(err);
      return {status, read_text(err)};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::string lock;
  try {
    lock = read_text(dir / out / ".poltrack.lock");
    ::kill(to_mpirun ? pid : static_cast<pid_t>(std::stol(lock)), signal);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "no rank 0 to stop (lock file '" << lock << "'): " << e.what();
    ::kill(pid, SIGKILL);
  }
  ::waitpid(pid, &status, 0);
  return {status, read_text(err)};
}

// Rank 0 stopped mid-run — by SIGTERM, as Slurm's scancel stops a job, then by SIGKILL,
// as a crash: the committed trials stay, each time a little more, and the same command
// resumes to the single process's outputs. SIGTERM gets rank 0's own message.
TEST(Mpi, AKilledRunResumes) {
  TempDir dir;
  // Long enough to be stopped twice midway; the sanitizer builds run about ten times slower.
  const int kTrials = kSanitized ? 300 : 2000;
  write_text(dir / "config.yaml", small_config(kTrials, 3000));
  ASSERT_EQ(run_poltrack("run config.yaml --quiet --out whole", dir.path()).status, 0);
  const auto [term, said] = stop_rank_zero(dir.path(), "mpi", 100, SIGTERM);
  EXPECT_FALSE(WIFEXITED(term) && WEXITSTATUS(term) == 0) << "the run was to be stopped before its end";
  EXPECT_NE(said.find("poltrack: interrupted by SIGTERM: "), std::string::npos) << said;
  EXPECT_NE(said.find("mpi/results.sqlite holds "), std::string::npos) << said;
  const std::int64_t first = stored_trials(dir / "mpi" / "results.sqlite");
  EXPECT_GE(first, 100);
  EXPECT_LT(first, 2 * kTrials);
  const auto [killed, ignored] = stop_rank_zero(dir.path(), "mpi", first + 100, SIGKILL);
  EXPECT_FALSE(WIFEXITED(killed) && WEXITSTATUS(killed) == 0);
  const std::int64_t second = stored_trials(dir / "mpi" / "results.sqlite");
  EXPECT_GE(second, first + 100);
  EXPECT_LT(second, 2 * kTrials);
  const auto again = run_mpi(2, "run config.yaml --quiet --threads 1 --out mpi", dir.path());
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.out.find(fmt::format("{} trials run, {} reused", 2 * kTrials - second, second)), std::string::npos)
      << again.out;
  expect_same_outputs(dir / "whole", dir / "mpi");
}

// The job stopped as a user stops it: SIGTERM to mpirun, which passes it on to every
// rank. Rank 0 says so, commits what finished and leaves no lock (a worker that died of
// it at once made mpirun kill rank 0 before it could: silent, its lock left behind).
TEST(Mpi, SigtermToMpirunEndsTheRunWithRankZerosMessageAndNoLock) {
  TempDir dir;
  write_text(dir / "config.yaml", small_config(kSanitized ? 300 : 2000, 3000));
  const auto [status, said] = stop_rank_zero(dir.path(), "mpi", 100, SIGTERM, true);
  EXPECT_FALSE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_NE(said.find("poltrack: interrupted by SIGTERM: "), std::string::npos) << said;
  EXPECT_FALSE(fs::exists(dir / "mpi" / ".poltrack.lock"));
  EXPECT_GE(stored_trials(dir / "mpi" / "results.sqlite"), 100);
  expect_consistent_and_resumable(dir, "mpi");
}

// A trial that throws on rank 1: the run stops, rank 0 names the rank, host, trial and
// error in one line, and exits 1; what was committed stays and resumes.
TEST(Mpi, ARankWhoseTrialFailsStopsTheRunWithAClearError) {
  TempDir dir;
  write_text(dir / "config.yaml", failing_config("throw", 2));
  const auto r = run_mpi(2, "run config.yaml --quiet --threads 1 --out mpi", dir.path());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("poltrack: rank 1 (host "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("strategy 'fail_on_rank', trial "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("fail_on_rank: the failure this test asked for"), std::string::npos) << r.err;
  expect_consistent_and_resumable(dir, "mpi");
}

// A rank that dies (SIGKILL): mpirun ends the job, rank 0 says it was stopped, and the
// store passes its checks and resumes.
TEST(Mpi, ARankThatDiesStopsTheRunAndTheStoreResumes) {
  TempDir dir;
  write_text(dir / "config.yaml", failing_config("kill", 2));
  const auto r = run_mpi(2, "run config.yaml --quiet --threads 1 --out mpi", dir.path());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("rank 1"), std::string::npos) << r.err;  // mpirun names the rank that died
  expect_consistent_and_resumable(dir, "mpi");
}

// A rank that cannot read the configuration (here: a strategy its plugin registers on
// rank 0 only) is refused at the start, by rank and host, before anything is written.
TEST(Mpi, ARankThatReadsTheConfigurationOtherwiseIsRefusedAtTheStart) {
  TempDir dir;
  write_text(dir / "config.yaml",
             small_config(4, 100) +
                 fmt::format("  - {{strategy: hold_on_rank_0}}\nplugins: ['{}']\n", POLTRACK_TEST_PLUGIN_RANK_FAILURE));
  ASSERT_EQ(run_poltrack("run config.yaml --quiet --out whole", dir.path()).status, 0);
  const auto r = run_mpi(2, "run config.yaml --quiet --threads 1 --out mpi", dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("poltrack: rank 1 (host "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("hold_on_rank_0"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "mpi"));
}
