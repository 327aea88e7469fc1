// SIGINT, SIGTERM and SIGHUP end a command with one message, exit status 128 + the
// signal, a consistent store and no lock left behind (core/stop_signal.hpp): a run,
// stopped as a user or a batch system stops it, then resumed; merge, repair and render
// asked to stop, each leaving nothing of its own behind and nothing of the user's lost.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <thread>

#include "app/commands.hpp"
#include "app/registrations.hpp"
#include "framework/core/stop_signal.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using namespace poltrack::test;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
long lines(const std::string& s) { return std::count(s.begin(), s.end(), '\n'); }

// The stop a signal would ask for, for one in-process command, and none after.
struct AskedToStop {
  explicit AskedToStop(int signal) { poltrack::request_stop(signal); }
  ~AskedToStop() { poltrack::request_stop(0); }
};

}  // namespace

// A run stopped by each signal midway: its message, its status, what it finished in the
// store and nothing else of it left (no lock, no temporary file); the same command then
// resumes from there.
TEST(Signals, EachSignalEndsARunWithOneMessageAndTheStoreResumes) {
  TempDir dir;
  const int kTrials = kSanitized ? 200 : 1000;
  write_text(dir / "c.yaml", small_config(kTrials, 3000));
  std::int64_t stored = 0;
  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) {
    const int pid =
        spawn_poltrack({"run", (dir / "c.yaml").string(), "--quiet", "--out", (dir / "out").string()}, dir / "log");
    ASSERT_GT(pid, 0);
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (stored_trials(dir / "out" / "results.sqlite") < stored + 20 && std::chrono::steady_clock::now() < give_up)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ::kill(pid, signal);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    const std::string log = read_text(dir / "log");
    const std::string name = poltrack::signal_name(signal);
    ASSERT_TRUE(WIFEXITED(status)) << name << " killed it: " << log;
    EXPECT_EQ(WEXITSTATUS(status), 128 + signal) << log;
    EXPECT_TRUE(contains(log, "poltrack: interrupted by " + name + ": ")) << log;
    EXPECT_TRUE(contains(log, "results.sqlite holds ")) << log;
    EXPECT_EQ(lines(log), 1) << log;
    for (const auto& [file, content] : snapshot(dir / "out"))
      EXPECT_TRUE(file == "results.sqlite" || file.starts_with("traces")) << name << " left " << file;
    const std::int64_t now = stored_trials(dir / "out" / "results.sqlite");
    EXPECT_GT(now, stored) << name;
    EXPECT_LT(now, 2 * kTrials) << name << ": stopped before the end";
    EXPECT_TRUE(contains(log, "holds " + std::to_string(now) + " finished trials")) << log;
    stored = now;
  }
  const poltrack::test::Run resumed = run_poltrack("run c.yaml --quiet --out out", dir.path());
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_TRUE(contains(resumed.out, fmt::format("{} trials run, {} reused", 2 * kTrials - stored, stored)))
      << resumed.out;
}

// Merge, repair and render asked to stop: each says so once, exits 128 + the signal and
// leaves nothing of its own behind — the merge removes the store it had begun (the
// README's promise for a merge that fails) — and nothing of the user's changes.
TEST(Signals, MergeRepairAndRenderStopWithNothingLeftOrLost) {
  TempDir dir;
  write_text(dir / "c.yaml", small_config(4, 60));
  for (int i = 1; i <= 3; ++i)
    ASSERT_EQ(run_poltrack(fmt::format("run c.yaml --quiet --shard {}/3 --out s{}", i, i), dir.path()).status, 0);
  ASSERT_EQ(run_poltrack("run c.yaml --quiet --out whole", dir.path()).status, 0);
  ASSERT_EQ(run_poltrack("render whole", dir.path()).status, 0);
  const auto before = snapshot(dir.path());
  const poltrack::Registry registry = poltrack::make_registry();
  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) {
    const std::string said = "poltrack: interrupted by " + poltrack::signal_name(signal) + ": ";
    std::ostringstream out, err;
    {
      const AskedToStop stop(signal);
      poltrack::MergeCommand merge;
      for (int i = 1; i <= 3; ++i) merge.shards.push_back((dir / fmt::format("s{}", i)).string());
      merge.out = (dir / "merged").string();
      EXPECT_EQ(poltrack::merge_command(merge, registry, out, err), 128 + signal);
      EXPECT_EQ(poltrack::repair_command((dir / "whole").string(), out, err), 128 + signal);
      poltrack::RenderCommand render;
      render.results = (dir / "whole").string();
      EXPECT_EQ(poltrack::render_command(render, out, err), 128 + signal);
    }
    EXPECT_EQ(lines(err.str()), 3) << err.str();
    std::istringstream in(err.str());
    for (std::string line; std::getline(in, line);) EXPECT_TRUE(line.starts_with(said)) << line;
    EXPECT_TRUE(contains(err.str(), "merged: the merge is undone, nothing of it is kept")) << err.str();
    EXPECT_FALSE(fs::exists(dir / "merged")) << "the folder the merge made, and all in it, is gone";
    EXPECT_EQ(snapshot(dir.path()), before);
  }
  // Unasked, the same merge goes through.
  std::ostringstream out, err;
  poltrack::MergeCommand merge;
  for (int i = 1; i <= 3; ++i) merge.shards.push_back((dir / fmt::format("s{}", i)).string());
  merge.out = (dir / "merged").string();
  EXPECT_EQ(poltrack::merge_command(merge, registry, out, err), 0) << err.str();
  EXPECT_EQ(read_text(dir / "merged" / "summary.csv"), read_text(dir / "whole" / "summary.csv"));
}
