// Every input the fuzzers found to crash or hang a reader (tests/fuzz/regressions/)
// replayed in the ordinary build: each must end with a poltrack error or a result,
// never a crash, a hang or another exception.
#include <gtest/gtest.h>

#include <filesystem>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "render/trace_file.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> inputs(const char* target) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(fs::path(POLTRACK_SOURCE_DIR) / "tests/fuzz/regressions" / target))
    out.push_back(e.path());
  return out;
}

}  // namespace

TEST(FuzzRegressions, ConfigInputsEndInAPoltrackError) {
  const poltrack::Registry registry = poltrack::make_registry();
  const auto files = inputs("fuzz_config");
  ASSERT_FALSE(files.empty());
  for (const fs::path& f : files) {
    // yaml_stray_comma: yaml-cpp's LoadAll reported empty documents forever on ",".
    EXPECT_THROW(poltrack::parse_experiment(poltrack::test::read_text(f), f.string(), registry), poltrack::Error) << f;
  }
}

TEST(FuzzRegressions, TraceInputsEndInAnError) {
  const auto files = inputs("fuzz_trace");
  ASSERT_FALSE(files.empty());
  for (const fs::path& f : files) {
    // period_out_of_range: a period of 9.9e18 was cast from double to int64 (undefined).
    EXPECT_THROW(poltrack::render::read_trace(f), std::runtime_error) << f;
  }
}
