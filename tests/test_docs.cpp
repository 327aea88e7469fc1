// The README is the users' reference: every metric written to a CSV must be defined there.
#include <gtest/gtest.h>

#include "framework/loop/metrics.hpp"
#include "test_support.hpp"

using namespace poltrack;

TEST(Docs, ReadmeDefinesEveryMetricWithItsUnit) {
  const std::string readme = test::read_text(std::string(POLTRACK_SOURCE_DIR) + "/README.md");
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
}
