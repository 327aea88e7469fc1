// A results folder poltrack wrote is poltrack's: every committed experiment runs
// again into a copy of its committed folder with --force, as `./setup.sh run` does
// on a fresh clone, and once more without it (a resume), and every file such a run
// leaves is one the folder's ownership check knows (core/results_layout.hpp), so an
// export, trace or figure the exporter adds cannot break a rerun unnoticed.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "framework/core/results_layout.hpp"
#include "framework/engine/results_folder.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using poltrack::test::read_text;
using poltrack::test::run_poltrack;
using poltrack::test::TempDir;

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
