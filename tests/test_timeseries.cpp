// The time-series figure (render/timeseries.cpp): a synthetic trace rendered with
// PLplot's pngcairo device and read back.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <chrono>
#include <cmath>
#include <csignal>
#include <set>
#include <thread>

#include "render/image.hpp"
#include "render/timeseries.hpp"
#include "tests/test_support.hpp"

namespace {

using poltrack::Stokes;
using poltrack::render::TraceFile;

// 200 periods of 1 µs: the output reaches the target after period 5, the target
// switches at period 100 and the output catches up a few periods later.
TraceFile synthetic_trace() {
  TraceFile t;
  const Stokes a(1, 0, 0), b(0, 0.6, 0.8);
  for (int i = 0; i < 200; ++i) {
    const Stokes target = i < 100 ? a : b;
    Stokes out = target;
    if (i < 5) out = Stokes(std::cos(0.4 * i) * 0.0 - 1.0 + 0.4 * i, std::sin(0.6 * i), 0.3).normalized();
    if (i >= 100 && i < 104) out = (a + (b - a) * (i - 100) / 4.0).normalized();
    if (i == 1) out = Stokes(-1, 0, 0);
    t.period.push_back(i);
    t.t_s.push_back(i * 1e-6);
    t.s_in.push_back(out);
    t.meas.push_back(out);
    t.s_out.push_back(out);
    t.target.push_back(target);
    t.chord.push_back((out - target).norm());
    std::string phase = "probe";
    if (i < 5 || (i >= 100 && i < 104))
      phase = "rotation";
    else if (i % 3 == 0)
      phase = "sgd";
    t.phase.push_back(phase);
  }
  return t;
}

poltrack::render::TimeseriesOptions options(int width, int height) {
  poltrack::render::TimeseriesOptions o;
  o.width = width;
  o.height = height;
  o.eps = 0.05;
  return o;
}

}  // namespace

TEST(RenderTimeseries, WritesPngOfAskedSizeWithLinesAndBackground) {
  poltrack::test::TempDir dir;
  const auto png = dir / "timeseries.png";
  poltrack::render::render_timeseries(synthetic_trace(), options(900, 1100), dir / "timeseries");
  ASSERT_TRUE(std::filesystem::exists(png));
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().filename(), "timeseries.png") << "left behind: " << e.path();

  const auto img = poltrack::render::read_png(png);
  EXPECT_EQ(img.width, 900);
  EXPECT_EQ(img.height, 1100);
  std::set<std::uint32_t> colors;
  long blue = 0, black = 0, red = 0, green = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const auto* p = img.at(x, y);
      colors.insert(p[0] << 16 | p[1] << 8 | p[2]);
      if (p[2] > 180 && p[0] < 90 && p[1] < 140) ++blue;
      if (p[0] < 40 && p[1] < 40 && p[2] < 40) ++black;
      if (p[0] > 180 && p[1] < 90 && p[2] < 90) ++red;
      if (p[1] > 130 && p[0] < 90 && p[2] < 100) ++green;
    }
  EXPECT_GT(colors.size(), 20u);
  EXPECT_GT(blue, 200);
  EXPECT_GT(black, 1000);
  EXPECT_GT(red, 20);
  EXPECT_GT(green, 20);
  const auto* corner = img.at(0, 0);
  EXPECT_EQ(corner[0], 255);
  EXPECT_EQ(corner[1], 255);
  EXPECT_EQ(corner[2], 255);
}

TEST(RenderTimeseries, DoesNotReadStdinWhenItIsClosed) {
  poltrack::test::TempDir dir;
  const auto png = dir / "closed_stdin.png";
  const TraceFile t = synthetic_trace();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(0);
    try {
      poltrack::render::render_timeseries(t, options(640, 800), dir / "closed_stdin");
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(0);
  }
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  pid_t done = 0;
  while ((done = ::waitpid(pid, &status, WNOHANG)) == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (done == 0) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    FAIL() << "render_timeseries hung with stdin closed";
  }
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(poltrack::render::read_png(png).width, 640);
}

TEST(RenderTimeseries, ThrowsNamingTheFileForAMissingFolder) {
  poltrack::test::TempDir dir;
  const auto png = dir / "no" / "such" / "folder" / "ts.png";
  try {
    poltrack::render::render_timeseries(synthetic_trace(), options(640, 800), png.parent_path() / "ts");
    FAIL() << "expected a throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(png.string()), std::string::npos) << e.what();
  }
}
