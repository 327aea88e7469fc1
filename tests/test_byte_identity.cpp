// Results change only on purpose. The three committed experiments are run with the
// built binary and every exported CSV and trace must equal, byte for byte, the
// expected files under tests/expected/<experiment>/ — and no trace may appear or
// vanish. A change that moves any number regenerates these files (and results/)
// in the same commit, with the reason: tests/expected/update.sh does it.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>

#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using poltrack::test::read_text;
using poltrack::test::run_poltrack;
using poltrack::test::TempDir;

namespace {

// The relative paths of the CSV files below `dir`, figures and the store excluded.
std::set<std::string> csv_files(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".csv") out.insert(fs::relative(e.path(), dir).string());
  return out;
}

// "" when equal, otherwise the first line that differs.
std::string first_difference(const std::string& expected, const std::string& actual) {
  if (expected == actual) return "";
  std::istringstream a(expected), b(actual);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ga = static_cast<bool>(std::getline(a, la)), gb = static_cast<bool>(std::getline(b, lb));
    if (!ga && !gb) return "the files differ only in their last newline";
    if (!ga || !gb || la != lb)
      return "line " + std::to_string(line) + ":\n  expected: " + (ga ? la : "<end of file>") +
             "\n  actual:   " + (gb ? lb : "<end of file>");
  }
}

class ByteIdentity : public ::testing::TestWithParam<std::string> {};

TEST_P(ByteIdentity, ExportsAndTracesEqualTheExpectedFiles) {
  const std::string experiment = GetParam();
  const fs::path source = POLTRACK_SOURCE_DIR;
  const fs::path expected = source / "tests/expected" / experiment;
  TempDir tmp;
  const auto run = run_poltrack("run '" + (source / "experiments" / (experiment + ".yaml")).string() + "' --out '" +
                                    (tmp / "out").string() + "' --quiet",
                                tmp.path());
  ASSERT_EQ(run.status, 0) << run.err;

  const std::set<std::string> want = csv_files(expected), got = csv_files(tmp / "out");
  ASSERT_GE(want.size(), 4u) << "tests/expected/" << experiment << " lacks its exports";
  EXPECT_EQ(want, got) << "the set of exported files and traces changed";
  for (const std::string& f : want) {
    if (!got.count(f)) continue;
    const std::string diff = first_difference(read_text(expected / f), read_text(tmp / "out" / f));
    EXPECT_EQ(diff, "") << experiment << "/" << f << " changed at " << diff;
  }
}

INSTANTIATE_TEST_SUITE_P(CommittedExperiments, ByteIdentity, ::testing::Values("paper", "compare", "drift_sweep"));

}  // namespace
