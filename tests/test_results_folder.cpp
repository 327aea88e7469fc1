// A results folder poltrack wrote is poltrack's: every committed experiment runs
// again into a copy of its committed folder with --force, as `./setup.sh run` does
// on a fresh clone, and once more without it (a resume), and every file such a run
// leaves is one the folder's ownership check knows (format/results_layout.hpp), so an
// export, trace or figure the exporter adds cannot break a rerun unnoticed.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "framework/engine/results_folder.hpp"
#include "framework/format/results_layout.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using poltrack::test::read_text;
using poltrack::test::run_poltrack;
using poltrack::test::TempDir;
using poltrack::test::write_text;

namespace {

const fs::path kSource = POLTRACK_SOURCE_DIR;

// The experiments whose results are committed under results/<name>/.
std::vector<std::string> committed_experiments() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(kSource / "experiments"))
    if (e.path().extension() == ".yaml" && fs::is_directory(kSource / "results" / e.path().stem()))
      out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

// The entries below `dir` that are not poltrack's, as the ownership check judges them.
std::vector<std::string> foreign_files(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const fs::path rel = e.path().lexically_relative(dir);
    if (!poltrack::is_results_file(rel, e.is_directory() && !e.is_symlink())) out.push_back(rel.string());
  }
  return out;
}

class CommittedFolder : public ::testing::TestWithParam<std::string> {};

// One trial a strategy and point: the ownership check runs before any trial, and the
// exports, traces and figures are the same files whatever the count.
TEST_P(CommittedFolder, RunsAgainWithForceAndThenResumes) {
  const std::string experiment = GetParam();
  TempDir tmp;
  const fs::path out = tmp / experiment;
  fs::copy(kSource / "results" / experiment, out, fs::copy_options::recursive);
  const std::string command = "run '" + (kSource / "experiments" / (experiment + ".yaml")).string() +
                              "' --trials 1 --quiet --out '" + out.string() + "'";
  const auto forced = run_poltrack(command + " --force", tmp.path());
  ASSERT_EQ(forced.status, 0) << forced.err;
  EXPECT_EQ(foreign_files(out), std::vector<std::string>{});
  const auto again = run_poltrack(command, tmp.path());
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.out.find("0 trials run"), std::string::npos) << again.out;
  // Every file the manifest lists is one poltrack knows as its own.
  const auto manifest = nlohmann::json::parse(read_text(out / std::string(poltrack::layout::kManifest)));
  for (const auto& f : manifest["files"]) EXPECT_TRUE(poltrack::is_results_file(f.get<std::string>(), false)) << f;
}

INSTANTIATE_TEST_SUITE_P(Experiments, CommittedFolder, ::testing::ValuesIn(committed_experiments()),
                         [](const auto& info) { return info.param; });

// A run holds its folder; a second run (another configuration) is refused and leaves
// the first run's lock in place, so a third with --force, and a repair, are refused as
// well, and the first run ends with every one of its trials. (A refused run once
// removed the lock on its way out: the --force run then got in and deleted the first
// run's store.)
TEST(FolderLock, ARefusedCommandNeverUnlocksAnothersFolder) {
  TempDir dir;
  const int kTrials = 2000;  // seconds of work: the other commands come while it runs
  write_text(dir / "first.yaml", poltrack::test::small_config(kTrials, 3000));
  write_text(dir / "other.yaml", poltrack::test::small_config(4, 100));
  const int pid = poltrack::test::spawn_poltrack(
      {"run", (dir / "first.yaml").string(), "--quiet", "--threads", "1", "--out", (dir / "out").string()},
      dir / "log");
  ASSERT_GT(pid, 0);
  int status = 0;
  bool ended = false;
  while (poltrack::test::stored_trials(dir / "out" / "results.sqlite") < 1 && !ended) {
    ended = ::waitpid(pid, &status, WNOHANG) == pid;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_FALSE(ended) << "the first run ended before the others were tried: " << read_text(dir / "log");
  const std::string lock = read_text(dir / "out" / std::string(poltrack::layout::kLock));
  for (const char* args : {"run other.yaml --quiet --out out", "run other.yaml --quiet --force --out out", "repair out",
                           "run first.yaml --quiet --force --out out"}) {
    const auto r = run_poltrack(args, dir.path());
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("another poltrack run is using this folder (pid " + std::to_string(pid) + ")"),
              std::string::npos)
        << args << ": " << r.err;
    EXPECT_EQ(read_text(dir / "out" / std::string(poltrack::layout::kLock)), lock) << args;
  }
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_text(dir / "log");
  EXPECT_EQ(poltrack::test::csv_column(dir / "out" / "trials.csv", "trial").size(), 2u * kTrials);
  EXPECT_FALSE(fs::exists(dir / "out" / std::string(poltrack::layout::kLock))) << "the holder removes it at its end";
}

TEST(ResultsLayout, EveryExportIsATopFileAndNoOtherName) {
  for (std::string_view e : poltrack::layout::kExports) {
    EXPECT_TRUE(poltrack::layout::is_top_file(e)) << e;
    EXPECT_TRUE(poltrack::is_results_file(std::string(e), false)) << e;
    EXPECT_FALSE(poltrack::is_results_file(std::string(e), true)) << e << " as a folder";
  }
  for (const char* other : {"notes.txt", "summary.csv.bak", "results.sqlite3", "figures.png", "trials_csv"})
    EXPECT_FALSE(poltrack::is_results_file(other, false)) << other;
}

}  // namespace
