// Recovery thresholds are configurable (`recovery: [first, second]`): the metric
// names, the store's histograms, recovery.csv and the ECDF follow them, a threshold
// shared with the default run gives the same numbers, and bad values are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "tests/test_support.hpp"

using namespace poltrack::test;
namespace fs = std::filesystem;

namespace {
const auto column = csv_column;
}  // namespace

TEST(RecoveryThresholds, NamesAndNumbersFollowTheConfiguredThresholds) {
  TempDir dir;
  write_text(dir / "default.yaml", small_config(4, 300));
  write_text(dir / "custom.yaml", small_config(4, 300) + "recovery: [0.1, 0.05]\n");
  ASSERT_EQ(run_poltrack("run default.yaml --out d --quiet", dir.path()).status, 0);
  const auto run = run_poltrack("run custom.yaml --out c --quiet", dir.path());
  ASSERT_EQ(run.status, 0) << run.err;

  // The first threshold is the default's: its columns are the same numbers.
  EXPECT_EQ(column(dir / "c" / "trials.csv", "recover_0p1_mean"), column(dir / "d" / "trials.csv", "recover_0p1_mean"));
  EXPECT_EQ(column(dir / "c" / "trials.csv", "recover_0p1_never"),
            column(dir / "d" / "trials.csv", "recover_0p1_never"));
  // The second is new: its columns replace recover_0p01_*.
  EXPECT_EQ(column(dir / "c" / "trials.csv", "recover_0p01_mean"), std::vector<std::string>{"<missing>"});
  const auto mean05 = column(dir / "c" / "trials.csv", "recover_0p05_mean");
  const auto mean1 = column(dir / "c" / "trials.csv", "recover_0p1_mean");
  ASSERT_EQ(mean05.size(), 8u);
  int compared = 0;
  for (std::size_t i = 0; i < mean05.size(); ++i) {
    if (mean05[i] == "nan" || mean1[i] == "nan") continue;
    EXPECT_GE(std::stod(mean05[i]), std::stod(mean1[i]));  // a tighter threshold takes at least as long
    ++compared;
  }
  EXPECT_GT(compared, 0);
  EXPECT_NE(column(dir / "c" / "summary.csv", "recover_0p05_max_mean").front(), "<missing>");
  const auto thresholds = column(dir / "c" / "recovery.csv", "threshold");
  EXPECT_NE(std::find(thresholds.begin(), thresholds.end(), "0.05"), thresholds.end());
  EXPECT_EQ(std::find(thresholds.begin(), thresholds.end(), "0.01"), thresholds.end());
  EXPECT_NE(read_text(dir / "c" / "manifest.json").find("\"recovery\": ["), std::string::npos);
  EXPECT_NE(run.out.find("chord < 0.1;"), std::string::npos) << run.out;
}

TEST(RecoveryThresholds, MetricNamesAreCheckedAgainstTheThresholds) {
  TempDir dir;
  write_text(dir / "c.yaml",
             small_config(2, 100) + "recovery: [0.2, 0.05]\n" + "stop: {metric: recover_0p1_mean, half_width: 1}\n");
  const auto r = run_poltrack("run c.yaml --out o --quiet", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("stop.metric: unknown metric 'recover_0p1_mean'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("recover_0p2_mean"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "o"));

  write_text(dir / "ok.yaml",
             small_config(2, 100) + "recovery: [0.2, 0.05]\n" + "stop: {metric: recover_0p2_mean, half_width: 1}\n");
  EXPECT_EQ(run_poltrack("run ok.yaml --out o --quiet", dir.path()).status, 0);
}

TEST(RecoveryThresholds, BadThresholdsAreRefused) {
  TempDir dir;
  const std::pair<const char*, const char*> cases[] = {{"[0.1]", "expected two chord thresholds"},
                                                       {"[0.1, 0.1]", "the two thresholds must differ"},
                                                       {"[0, 0.5]", "must be > 0 and <= 2"},
                                                       {"[0.1, 3]", "must be > 0 and <= 2"},
                                                       {"[0.1, x]", "expected a number"}};
  for (const auto& [value, words] : cases) {
    write_text(dir / "c.yaml", small_config(1, 50) + "recovery: " + value + "\n");
    const auto r = run_poltrack("run c.yaml --out o --quiet", dir.path());
    EXPECT_EQ(r.status, 2) << value;
    EXPECT_NE(r.err.find("c.yaml:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(words), std::string::npos) << value << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "o"));
  }
}
