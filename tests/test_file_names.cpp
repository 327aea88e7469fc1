// File names without shell metacharacters (framework/format/file_names.hpp): every
// character a label may hold, random labels, a sweep point's name, two labels of one
// file name refused, a run's traces and figures under the safe names with the labels
// kept inside the files, and a folder of the former names still rendered.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

#include "framework/format/file_names.hpp"
#include "framework/format/names.hpp"
#include "framework/format/trace_path.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using poltrack::file_safe;
using poltrack::point_file_name;
using poltrack::test::read_text;
using poltrack::test::run_poltrack;
using poltrack::test::small_config;
using poltrack::test::TempDir;
using poltrack::test::write_text;

namespace {

bool safe(const std::string& name) {
  if (name.empty() || name.front() == '-') return false;
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && std::string_view("-_=.").find(c) == std::string_view::npos)
      return false;
  return true;
}

}  // namespace

TEST(FileNames, EveryCharacterALabelMayHold) {
  EXPECT_EQ(file_safe("hybrid[oracle]"), "hybrid-oracle");
  EXPECT_EQ(file_safe("hybrid[eps=0.1]"), "hybrid-eps=0.1");
  EXPECT_EQ(file_safe("a+b"), "a_b");
  EXPECT_EQ(file_safe("-x"), "_x");
  EXPECT_EQ(file_safe("[x]"), "_x");
  EXPECT_EQ(file_safe("plain_name-1.5"), "plain_name-1.5");
  EXPECT_EQ(file_safe(""), "_");
  EXPECT_EQ(file_safe("."), "_");
  EXPECT_EQ(file_safe(".."), "_.");
  EXPECT_EQ(file_safe(".hidden"), ".hidden");
  EXPECT_EQ(file_safe("a b*?/\\'\"$`;&|<>(){}!~#%^,:"), "a_b________________________");
}

TEST(FileNames, RandomLabelsGiveSafeNamesAndTheRuleIsIdempotent) {
  const std::string alphabet = "abcXYZ0189_-.+=[] *?/";
  std::mt19937 rng(20261224);
  for (int i = 0; i < 2000; ++i) {
    std::string label(1 + rng() % 20, 'a');
    for (char& c : label) c = alphabet[rng() % alphabet.size()];
    const std::string f = file_safe(label);
    EXPECT_TRUE(safe(f)) << label << " -> " << f;
    EXPECT_EQ(file_safe(f), f) << label;
  }
}

TEST(FileNames, APointsNameShowsItsSweptValues) {
  EXPECT_EQ(point_file_name(2, "random_walk", {{"drift.linewidth", "100", "Hz"}}), "2-random_walk-linewidth=100Hz");
  EXPECT_EQ(point_file_name(0, "default", {}), "0-default");
  // A unit that is not a safe name is left out; an exponent's sign goes.
  EXPECT_EQ(
      point_file_name(3, "scrambler", {{"drift.rate", "1e+06", "rad/s"}, {"polarimeter.noise_deg", "0.25", "deg"}}),
      "3-scrambler-rate=1e06-noise_deg=0.25deg");
  EXPECT_EQ(point_file_name(1, "v", {{"drift.speed", "5", "1"}}), "1-v-speed=5");
  // Too long to fit: the index and the variant alone.
  const std::string long_value(90, '7');
  EXPECT_EQ(point_file_name(4, "v", {{"drift.speed", long_value, ""}}), "4-v");
}

// The engine writes a trace by trace_path() and render finds it by parse_trace_path():
// random labels, points and trials go there and back.
TEST(FileNames, ATracePathRoundTrips) {
  std::mt19937_64 rng(31);
  std::uniform_int_distribution<int> ch(32, 126), len(1, 24);
  std::uniform_int_distribution<std::int64_t> trial(0, 1000000000), point(0, 99999);
  for (int i = 0; i < 500; ++i) {
    std::string label;
    for (int n = len(rng); n > 0; --n) label += static_cast<char>(ch(rng));
    const std::int64_t p = point(rng), k = trial(rng);
    const std::string folder = point_file_name(p, "random_walk", {{"drift.linewidth", "100", "Hz"}});
    const std::string path = poltrack::trace_path(folder, label, k);
    const auto back = poltrack::parse_trace_path(path);
    ASSERT_TRUE(back) << path;
    EXPECT_EQ(back->point_folder, folder);
    EXPECT_EQ(back->label, file_safe(label));
    EXPECT_EQ(back->trial, k);
    EXPECT_EQ(back->point(), p);
  }
}

TEST(FileNames, WhatIsNotATracePathIsRefused) {
  for (const char* path :
       {"traces/0-x/hybrid/trial_.csv", "traces/0-x/hybrid/trial_3x.csv", "traces/0-x/hybrid/trial_-3.csv",
        "traces/0-x/hybrid/trial_ 3.csv", "traces/0-x/hybrid/trial_3.txt", "traces/0-x/trial_3.csv",
        "traces/0-x/a/b/trial_3.csv", "figures/0-x/hybrid/trial_3.csv", "traces/0-x/hybrid/run_3.csv", ""})
    EXPECT_FALSE(poltrack::parse_trace_path(path)) << path;
}

TEST(FileNames, AThresholdTagHasNoDotOrSign) {
  EXPECT_EQ(poltrack::threshold_tag(0.1), "0p1");
  EXPECT_EQ(poltrack::threshold_tag(0.01), "0p01");
  EXPECT_EQ(poltrack::threshold_tag(2), "2");
  EXPECT_EQ(poltrack::threshold_tag(1e-5), "1em05");
}

TEST(FileNames, TwoLabelsOfOneFileNameAreRefused) {
  TempDir dir;
  write_text(dir / "x.yaml",
             small_config(2, 100) + "  - {strategy: hold, label: 'a[b]'}\n  - {strategy: hold, label: a-b}\n");
  const auto r = run_poltrack("run x.yaml --quiet --out out", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("labels 'a[b]' and 'a-b' have the same file name 'a-b'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(FileNames, ARunWritesSafeNamesAndKeepsTheLabelsInside) {
  TempDir dir;
  write_text(dir / "x.yaml", small_config(2, 100) + "  - {strategy: hold, label: 'x+y[z]'}\nrender: {ecdf: false}\n");
  const auto r = run_poltrack("run x.yaml --quiet --out out", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "out/traces/0-default/x_y-z/trial_0.csv"));
  EXPECT_TRUE(fs::exists(dir / "out/traces/0-default/hybrid-oracle/trial_1.csv"));
  EXPECT_TRUE(fs::exists(dir / "out/figures/sphere-0-default-x_y-z-trial0.png"));
  EXPECT_TRUE(fs::exists(dir / "out/figures/timeseries-0-default-hybrid-oracle-trial0.png"));
  for (const auto& e : fs::recursive_directory_iterator(dir / "out"))
    EXPECT_TRUE(safe(e.path().filename().string()) || e.path().filename().string()[0] == '.') << e.path();
  EXPECT_EQ(poltrack::test::csv_column(dir / "out/summary.csv", "strategy"),
            (std::vector<std::string>{"hybrid[oracle]", "hybrid-measured", "x+y[z]"}));
}

// A folder of the former names (the label as it is in its trace folder) is drawn under
// the safe names.
TEST(FileNames, AFolderOfTheFormerNamesIsStillRendered) {
  TempDir dir;
  write_text(dir / "x.yaml", small_config(2, 100));
  ASSERT_EQ(run_poltrack("run x.yaml --quiet --out out", dir.path()).status, 0);
  fs::rename(dir / "out/traces/0-default/hybrid-oracle", dir / "out/traces/0-default/hybrid[oracle]");
  std::string manifest = read_text(dir / "out/manifest.json");
  for (auto at = manifest.find("0-default/hybrid-oracle/"); at != std::string::npos;
       at = manifest.find("0-default/hybrid-oracle/"))
    manifest.replace(at, 24, "0-default/hybrid[oracle]/");
  write_text(dir / "out/manifest.json", manifest);
  const auto r = run_poltrack("render out --out figs", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "figs/sphere-0-default-hybrid-oracle-trial0.png")) << r.out;
  EXPECT_TRUE(fs::exists(dir / "figs/timeseries-0-default-hybrid-oracle-trial1.png")) << r.out;
}
