// The command line as a newcomer meets it: --version says what was built, a
// mistyped command or flag gets the closest name, every message carries the
// program's prefix once, `list` keeps its columns whatever a unit's length, and
// `init` writes a starter experiment that `run` accepts as it is.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <sstream>
#include <string>

#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using poltrack::test::read_text;
using poltrack::test::run_poltrack;
using poltrack::test::TempDir;
using poltrack::test::write_text;

namespace {

std::size_t count_of(const std::string& text, const std::string& word) {
  std::size_t n = 0;
  for (auto at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) ++n;
  return n;
}

}  // namespace

TEST(CliUsability, VersionNamesTheBuild) {
  TempDir dir;
  const auto r = run_poltrack("--version", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(^poltrack \d+\.\d+\.\d+ \(plugin ABI )"))) << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(git revision: [0-9a-f]{7,})"))) << r.out;
  EXPECT_NE(r.out.find("compiler: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(POLTRACK_HAVE_MPI ? "MPI executor: built" : "MPI executor: not built"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("sphere figures' off-screen OpenGL:\n  osmesa (/"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  egl (libEGL.so.1): works"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  renderer: auto takes osmesa"), std::string::npos) << r.out;
}

TEST(CliUsability, AMistypedCommandGetsTheClosestName) {
  TempDir dir;
  const auto r = run_poltrack("rnu experiments/paper.yaml", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("poltrack: unknown command 'rnu'; did you mean 'run'?"), std::string::npos) << r.err;
  const auto far = run_poltrack("frobnicate", dir.path());
  EXPECT_EQ(far.status, 2);
  EXPECT_NE(far.err.find("unknown command 'frobnicate' (commands: run, list"), std::string::npos) << far.err;
}

TEST(CliUsability, AMistypedFlagGetsTheClosestName) {
  TempDir dir;
  write_text(dir / "x.yaml", poltrack::test::small_config());
  for (const char* args : {"run x.yaml --thread 1", "run x.yaml --thread=1", "run --thread 1 x.yaml"}) {
    const auto r = run_poltrack(args, dir.path());
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_NE(r.err.find("poltrack: run: unknown option '--thread'; did you mean '--threads'?"), std::string::npos)
        << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "results")) << args;
  }
  const auto top = run_poltrack("--versoin", dir.path());
  EXPECT_EQ(top.status, 2);
  EXPECT_NE(top.err.find("poltrack: unknown option '--versoin'; did you mean '--version'?"), std::string::npos)
      << top.err;
  const auto render = run_poltrack("render out --azimut 3", dir.path());
  EXPECT_EQ(render.status, 2);
  EXPECT_NE(render.err.find("did you mean '--azimuth'?"), std::string::npos) << render.err;
}

TEST(CliUsability, EachMessageHasTheProgramsPrefixOnce) {
  TempDir dir;
  write_text(dir / "x.yaml", poltrack::test::small_config());
  ASSERT_EQ(run_poltrack("run x.yaml --quiet --out out", dir.path()).status, 0);
  for (const char* args : {"render out --size 301 --animation", "run x.yaml --plugin gone.so --out o2",
                           "run x.yaml --trials 0 --out o3", "run missing.yaml", "list --plugin gone.so"}) {
    const auto r = run_poltrack(args, dir.path());
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_EQ(count_of(r.err, "poltrack:"), 1u) << args << ": " << r.err;
    for (const char* again : {"poltrack run:", "poltrack render:", "poltrack list:"})
      EXPECT_EQ(count_of(r.err, again), 0u) << args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("poltrack: ", 0), 0u) << args << ": " << r.err;
  }
}

// Every option row of `list` puts its unit and its default at the same columns.
TEST(CliUsability, ListKeepsItsColumns) {
  TempDir dir;
  const auto r = run_poltrack("list", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream in(r.out);
  std::size_t default_at = std::string::npos, rows = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.size() < 7 || line.rfind("      ", 0) != 0 || line[6] == ' ') continue;  // an option row
    const auto at = line.find(" default ");
    ASSERT_NE(at, std::string::npos) << line;
    if (default_at == std::string::npos) default_at = at;
    EXPECT_EQ(at, default_at) << line;
    ++rows;
  }
  EXPECT_GT(rows, 50u);
  EXPECT_NE(r.out.find("budget"), std::string::npos);  // the option whose unit once broke the columns
}

TEST(CliUsability, InitWritesAStarterThatRunsAsItIs) {
  TempDir dir;
  const auto init = run_poltrack("init starter.yaml", dir.path());
  ASSERT_EQ(init.status, 0) << init.err;
  const std::string text = read_text(dir / "starter.yaml");
  for (const char* section : {"\nscenario:\n", "\n  drift:\n", "\n  targets:\n", "\n  device:\n", "\n  polarimeter:\n",
                              "\n  calibration:\n", "\nstrategies:\n", "\n# stop:", "\nrender:\n", "\nlimits:\n"})
    EXPECT_NE(text.find(section), std::string::npos) << section;
  const auto run = run_poltrack("run starter.yaml --quiet --out out", dir.path());
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("60 trials run"), std::string::npos) << run.out;  // 20 trials x 3 strategies
  // Its commented sections run too, once uncommented.
  std::string all = text;
  for (const char* line : {"# variants:", "#   - {name: slow", "#   - {name: fast", "# recovery:"}) {
    const auto at = all.find(line);
    ASSERT_NE(at, std::string::npos) << line;
    all.erase(at, 2);
  }
  write_text(dir / "all.yaml", all);
  const auto variants = run_poltrack("run all.yaml --quiet --trials 2 --out all", dir.path());
  ASSERT_EQ(variants.status, 0) << variants.err;
  EXPECT_NE(variants.out.find("12 trials run"), std::string::npos) << variants.out;  // 2 x 3 x 2 variants
  // An existing file is kept unless --force.
  write_text(dir / "mine.yaml", "my own\n");
  const auto again = run_poltrack("init mine.yaml", dir.path());
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.err.find("mine.yaml: already exists"), std::string::npos) << again.err;
  EXPECT_EQ(read_text(dir / "mine.yaml"), "my own\n");
  EXPECT_EQ(run_poltrack("init mine.yaml --force", dir.path()).status, 0);
  EXPECT_EQ(read_text(dir / "mine.yaml"), text);
}
