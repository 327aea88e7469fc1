// The users' reference: every metric written to a CSV is defined in docs/outputs.md; the
// README gives the two commands, and CI runs both.
#include <gtest/gtest.h>

#include "framework/loop/metrics.hpp"
#include "tests/test_support.hpp"

using namespace poltrack;

TEST(Docs, OutputsPageDefinesEveryMetricWithItsUnit) {
  const std::string readme = test::read_text(std::string(POLTRACK_SOURCE_DIR) + "/docs/outputs.md");
  for (std::size_t m = 0; m < kMetricCount; ++m) {
    const MetricInfo& info = metric_info(static_cast<Metric>(m));
    const std::string row = "| `" + std::string(info.name) + "` | " + std::string(info.unit) + " | ";
    EXPECT_NE(readme.find(row), std::string::npos) << info.name;
  }
}

TEST(Docs, ReadmeGivesTheTwoCommands) {
  const std::string readme = test::read_text(std::string(POLTRACK_SOURCE_DIR) + "/README.md");
  EXPECT_NE(readme.find("./setup.sh run"), std::string::npos);
  EXPECT_NE(readme.find("./setup.sh test"), std::string::npos);
  const std::string ci = test::read_text(std::string(POLTRACK_SOURCE_DIR) + "/.ci/run");
  EXPECT_NE(ci.find("./setup.sh test"), std::string::npos);
  EXPECT_NE(ci.find("./setup.sh run"), std::string::npos);
}
