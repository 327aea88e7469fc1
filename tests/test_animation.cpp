// The trace animation (render/animation): frames are prefixes of the trace (or a
// trail of it) with the current period marked, the MP4 has the asked frames, size
// and codec, frames reach ffmpeg in order whatever the thread count, and every
// failure is a clear message that leaves no file behind. Synthetic traces with
// known geometry; small images so the suite stays quick.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <optional>
#include <string>

#include "framework/core/error.hpp"
#include "render/animation.hpp"
#include "tests/test_support.hpp"

using namespace poltrack;
using namespace poltrack::render;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using Rgb = std::array<std::uint8_t, 3>;
const Rgb kRed{220, 0, 0}, kGreen{0, 160, 0};

Rgb pixel(const Image& img, const Projected& q) {
  const std::uint8_t* p = img.at(static_cast<int>(std::floor(q.x)), static_cast<int>(std::floor(q.y)));
  return {p[0], p[1], p[2]};
}

struct ViewFrame {
  Stokes dir, right, up;
};
ViewFrame view_frame(const SphereView& v) {
  const double az = v.azimuth_deg * kDeg, el = v.elevation_deg * kDeg;
  ViewFrame f;
  f.dir = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
  f.right = {-std::sin(az), std::cos(az), 0.0};
  f.up = f.dir.cross(f.right);
  return f;
}

// n periods on the front hemisphere: the input climbs a long vertical arc on the right
// of the disk; the output goes once round a circle (0.3 radii) about a fixed
// target on the left, so every period's output has its own pixel.
TraceFile synthetic_trace(const SphereView& v, int n) {
  const ViewFrame f = view_frame(v);
  const Stokes target = (f.dir - 0.45 * f.right + 0.05 * f.up).normalized();
  TraceFile t;
  for (int i = 0; i < n; ++i) {
    const double phi = 2 * std::numbers::pi * i / n;
    t.period.push_back(i + 1);
    t.t_s.push_back((i + 1) * 1e-6);
    t.s_in.push_back(
        (f.dir + 0.5 * f.right + 1.6 * (-0.5 + static_cast<double>(i) / std::max(1, n - 1)) * f.up).normalized());
    t.s_out.push_back((target + 0.3 * (std::cos(phi) * f.right + std::sin(phi) * f.up)).normalized());
    t.meas.push_back(t.s_out.back());
    t.target.push_back(target);
    t.chord.push_back((t.s_out.back() - target).norm());
    t.phase.push_back("sgd");
  }
  return t;
}

AnimationOptions small_options(int size, int frames) {
  AnimationOptions o;
  EXPECT_EQ(o.view.samples, 2);  // the video default
  o.view.width = o.view.height = size;
  o.view.samples = 1;
  o.view.labels = false;
  o.frames = frames;
  o.fps = 30;
  return o;
}

// Sets PATH for the lifetime of the object.
class PathGuard {
 public:
  explicit PathGuard(const std::string& path) {
    if (const char* p = std::getenv("PATH")) old_ = p;
    ::setenv("PATH", path.c_str(), 1);
  }
  ~PathGuard() {
    if (old_)
      ::setenv("PATH", old_->c_str(), 1);
    else
      ::unsetenv("PATH");
  }
  PathGuard(const PathGuard&) = delete;
  PathGuard& operator=(const PathGuard&) = delete;

 private:
  std::optional<std::string> old_;
};

std::string current_path_env() {
  const char* p = std::getenv("PATH");
  return p ? p : "";
}

// An executable script `ffmpeg` in `dir`.
void fake_ffmpeg(const fs::path& dir, const std::string& body) {
  test::write_text(dir / "ffmpeg", "#!/bin/sh\n" + body);
  fs::permissions(dir / "ffmpeg", fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec);
}

int files_in(const fs::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

std::string run_capture(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  ::pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

std::string error_of(const TraceFile& t, const AnimationOptions& o, const fs::path& mp4) {
  try {
    render_animation(t, o, mp4);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no exception)";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(AnimationFrames, SpreadEvenlyAndEndAtTheLastPeriod) {
  const AnimationOptions o = small_options(128, 30);
  const TraceFile t = synthetic_trace(o.view, 100);
  ASSERT_EQ(animation_frame_count(t, o), 30);
  EXPECT_EQ(animation_frame_period(t, o, 29), 99u);
  for (int k = 1; k < 30; ++k) EXPECT_GT(animation_frame_period(t, o, k), animation_frame_period(t, o, k - 1));
  EXPECT_THROW(animation_frame_period(t, o, 30), poltrack::Error);
  EXPECT_THROW(animation_frame_period(t, o, -1), poltrack::Error);
  // Fewer periods than frames: one frame per period.
  const TraceFile shorter = synthetic_trace(o.view, 12);
  ASSERT_EQ(animation_frame_count(shorter, o), 12);
  for (int k = 0; k < 12; ++k) EXPECT_EQ(animation_frame_period(shorter, o, k), static_cast<std::size_t>(k));
}

TEST(AnimationFrame, IsAPrefixOfTheTraceWithTheCurrentPeriodMarked) {
  AnimationOptions o = small_options(256, 12);
  const TraceFile t = synthetic_trace(o.view, 12);
  const Image empty = render_sphere(o.view, {});
  for (int k : {0, 5, 11}) {
    const Image img = render_animation_frame(t, o, k);
    ASSERT_EQ(img.width, 256);
    ASSERT_EQ(img.height, 256);
    ASSERT_EQ(img.rgba.size(), 256u * 256u * 4u);
    // Background where nothing is drawn (a corner).
    EXPECT_EQ(img.rgba[0], 255);
    EXPECT_EQ(img.rgba[1], 255);
    EXPECT_EQ(img.rgba[2], 255);
    // The current output and input, and every earlier output, in their colors.
    const Projected out = project(o.view, t.s_out[k]), in = project(o.view, t.s_in[k]);
    ASSERT_TRUE(out.front);
    EXPECT_EQ(pixel(img, out), kRed) << "frame " << k;
    EXPECT_EQ(pixel(img, in), kGreen) << "frame " << k;
    for (int i = 0; i < k; ++i)
      EXPECT_EQ(pixel(img, project(o.view, t.s_out[i])), kRed) << "frame " << k << " period " << i;
    // Later periods are not drawn: the empty sphere shows there.
    for (int i = k + 1; i < 12; ++i) {
      const Projected later = project(o.view, t.s_out[i]);
      EXPECT_EQ(pixel(img, later), pixel(empty, later)) << "frame " << k << " shows period " << i;
    }
    if (k + 1 < 12) {
      const Projected later_in = project(o.view, t.s_in[k + 1]);
      EXPECT_EQ(pixel(img, later_in), pixel(empty, later_in)) << "frame " << k;
    }
  }
  // The current output is a larger marker than the trajectory's points: a pixel
  // 1.2 point sizes from its centre is still red, and not around an earlier point.
  const Image last = render_animation_frame(t, o, 11);
  const Projected c = project(o.view, t.s_out[11]), e = project(o.view, t.s_out[3]);
  EXPECT_EQ(pixel(last, {c.x, c.y - 1.2 * o.view.point_size, true}), kRed);
  EXPECT_NE(pixel(last, {e.x, e.y - 1.2 * o.view.point_size, true}), kRed);
  // The target is a black ring, hollow: the sphere shows at its centre.
  const Projected g = project(o.view, t.target[0]);
  EXPECT_EQ(pixel(last, g), pixel(empty, g));
  for (double phi : {0.0, 1.0, 2.5, 4.0})
    EXPECT_EQ(
        pixel(last, {g.x + 2 * o.view.point_size * std::cos(phi), g.y + 2 * o.view.point_size * std::sin(phi), true}),
        (Rgb{0, 0, 0}))
        << phi;
  // Out of range frames and bad options.
  EXPECT_THROW(render_animation_frame(t, o, 12), poltrack::Error);
  o.frames = 0;
  EXPECT_THROW(render_animation_frame(t, o, 0), poltrack::Error);
}

TEST(AnimationFrame, TrailDropsOldPeriods) {
  AnimationOptions o = small_options(256, 12);
  const TraceFile t = synthetic_trace(o.view, 12);
  const Image empty = render_sphere(o.view, {});
  const Image all = render_animation_frame(t, o, 10);
  o.trail = 3;  // periods 7..10
  const Image trail = render_animation_frame(t, o, 10);
  for (int i = 0; i <= 10; ++i) {
    const Projected q = project(o.view, t.s_out[i]);
    EXPECT_EQ(pixel(all, q), kRed) << "period " << i;
    if (i >= 7)
      EXPECT_EQ(pixel(trail, q), kRed) << "period " << i;
    else
      EXPECT_EQ(pixel(trail, q), pixel(empty, q)) << "period " << i << " is older than the trail";
  }
  const Projected old_in = project(o.view, t.s_in[2]);
  EXPECT_EQ(pixel(all, old_in), kGreen);
  EXPECT_EQ(pixel(trail, old_in), pixel(empty, old_in));
  EXPECT_EQ(pixel(trail, project(o.view, t.s_in[10])), kGreen);
}

TEST(AnimationVideo, WritesAnH264Mp4WithTheAskedFramesAndSize) {
  ASSERT_TRUE(std::system("command -v ffmpeg >/dev/null && command -v ffprobe >/dev/null") == 0)
      << "ffmpeg/ffprobe not on PATH (./setup.sh installs the Debian package ffmpeg)";
  test::TempDir dir;
  AnimationOptions o = small_options(128, 30);
  o.view.width = 160;  // not square
  const TraceFile t = synthetic_trace(o.view, 45);
  const fs::path mp4 = dir / "trial0.mp4";
  render_animation(t, o, mp4);
  ASSERT_TRUE(fs::exists(mp4));
  EXPECT_EQ(files_in(dir.path()), 1) << "a temporary file was left behind";
  const std::string probe = run_capture(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=nb_read_frames,width,height,codec_name -of csv=p=0 '" +
      mp4.string() + "'");
  EXPECT_EQ(probe, "h264,160,128,30");
  const std::string format = run_capture(
      "ffprobe -v error -select_streams v:0 -show_entries "
      "stream=pix_fmt,r_frame_rate -of csv=p=0 '" +
      mp4.string() + "'");
  EXPECT_EQ(format, "yuv420p,30/1");
}

TEST(AnimationVideo, FramesReachFfmpegInOrderWhateverTheThreads) {
  // A stand-in ffmpeg that stores its raw input as the "video".
  test::TempDir bin, dir;
  fake_ffmpeg(bin.path(), "for last; do :; done\nexec /bin/cat > \"$last\"\n");
  PathGuard path(bin.path().string() + ":" + current_path_env());
  AnimationOptions o = small_options(128, 30);
  const TraceFile t = synthetic_trace(o.view, 45);
  std::string expected;
  for (int k = 0; k < 30; ++k) {
    const Image img = render_animation_frame(t, o, k);
    for (std::size_t i = 0; i < img.rgba.size(); i += 4)
      expected.append(reinterpret_cast<const char*>(&img.rgba[i]), 3);
  }
  ASSERT_EQ(expected.size(), 30u * 128u * 128u * 3u);
  for (int threads : {1, 2}) {
    o.threads = threads;
    const fs::path out = dir / ("raw" + std::to_string(threads) + ".mp4");
    render_animation(t, o, out);
    EXPECT_TRUE(test::read_text(out) == expected) << "threads " << threads;
  }
  EXPECT_EQ(files_in(dir.path()), 2);
}

TEST(AnimationErrors, FfmpegMissingIsAClearErrorAndLeavesNoFile) {
  test::TempDir empty_bin, dir;
  const AnimationOptions o = small_options(128, 30);
  const TraceFile t = synthetic_trace(o.view, 30);
  const fs::path mp4 = dir / "video.mp4";
  std::string err;
  {
    PathGuard path(empty_bin.path().string());
    err = error_of(t, o, mp4);
  }
  EXPECT_TRUE(contains(err, "ffmpeg not found on PATH (install the Debian package ffmpeg)")) << err;
  EXPECT_TRUE(contains(err, "video.mp4")) << err;
  EXPECT_EQ(files_in(dir.path()), 0);
}

TEST(AnimationErrors, FfmpegFailingReportsItsStderrAndKeepsTheExistingFile) {
  test::TempDir bin, dir;
  const AnimationOptions o = small_options(128, 30);
  const TraceFile t = synthetic_trace(o.view, 30);
  const fs::path mp4 = dir / "video.mp4";
  test::write_text(mp4, "the previous video");
  PathGuard path(bin.path().string() + ":" + current_path_env());
  // Dies at once, before reading a frame: the writes meet a closed pipe (SIGPIPE
  // must not kill this process) and the error is ffmpeg's.
  fake_ffmpeg(bin.path(), "echo 'fake ffmpeg: starting' >&2\necho 'fake ffmpeg: encoder exploded' >&2\nexit 3\n");
  std::string err = error_of(t, o, mp4);
  EXPECT_TRUE(contains(err, "video.mp4")) << err;
  EXPECT_TRUE(contains(err, "ffmpeg exited with status 3")) << err;
  EXPECT_TRUE(contains(err, "encoder exploded")) << err;
  EXPECT_EQ(test::read_text(mp4), "the previous video");
  EXPECT_EQ(files_in(dir.path()), 1);
  // Reads everything, then fails.
  fake_ffmpeg(bin.path(), "/bin/cat >/dev/null\necho 'fake ffmpeg: disk on fire' >&2\nexit 1\n");
  err = error_of(t, o, mp4);
  EXPECT_TRUE(contains(err, "ffmpeg exited with status 1")) << err;
  EXPECT_TRUE(contains(err, "disk on fire")) << err;
  EXPECT_EQ(test::read_text(mp4), "the previous video");
  EXPECT_EQ(files_in(dir.path()), 1);
  // Succeeds without writing anything.
  fake_ffmpeg(bin.path(), "/bin/cat >/dev/null\nfor last; do :; done\n: > \"$last\"\n");
  err = error_of(t, o, mp4);
  EXPECT_TRUE(contains(err, "ffmpeg wrote no video")) << err;
  EXPECT_EQ(test::read_text(mp4), "the previous video");
  EXPECT_EQ(files_in(dir.path()), 1);
}

TEST(AnimationErrors, BadOptionsAndEmptyTracesAreRejectedBeforeFfmpegRuns) {
  test::TempDir bin, dir;
  // An ffmpeg that would leave a trace of having run.
  fake_ffmpeg(bin.path(), "touch '" + (dir / "ran").string() + "'\nexit 0\n");
  PathGuard path(bin.path().string() + ":" + current_path_env());
  const AnimationOptions good = small_options(128, 30);
  const TraceFile t = synthetic_trace(good.view, 30);
  const fs::path mp4 = dir / "video.mp4";
  auto with = [&](auto edit) {
    AnimationOptions o = good;
    edit(o);
    return error_of(t, o, mp4);
  };
  std::string err = with([](AnimationOptions& o) { o.frames = 0; });
  EXPECT_TRUE(contains(err, "video.mp4") && contains(err, "frames must be at least 1")) << err;
  err = with([](AnimationOptions& o) { o.fps = 0; });
  EXPECT_TRUE(contains(err, "fps must be in 1..240")) << err;
  err = with([](AnimationOptions& o) { o.fps = 241; });
  EXPECT_TRUE(contains(err, "fps must be in 1..240")) << err;
  err = with([](AnimationOptions& o) { o.view.width = 127; });
  EXPECT_TRUE(contains(err, "127x128 is odd") && contains(err, "even")) << err;
  err = with([](AnimationOptions& o) { o.trail = -1; });
  EXPECT_TRUE(contains(err, "trail")) << err;
  err = with([](AnimationOptions& o) { o.threads = -2; });
  EXPECT_TRUE(contains(err, "threads")) << err;
  err = error_of(TraceFile{}, good, mp4);
  EXPECT_TRUE(contains(err, "the trace has no periods")) << err;
  EXPECT_THROW(render_animation_frame(TraceFile{}, good, 0), poltrack::Error);
  EXPECT_EQ(files_in(dir.path()), 0);
}
