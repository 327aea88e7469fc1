// The trace animation: frames with render_sphere, in parallel through a oneTBB
// pipeline (a few frames per thread in flight, written in order), encoded by an
// ffmpeg child process reading raw RGB24 on its stdin.
//
// ffmpeg is found on PATH by hand (for a clear message when it is missing) and
// started with posix_spawn, no shell: stdin is a pipe, stdout /dev/null, stderr a
// memory file read back for the error message. The write end of the pipe may be
// written from any TBB thread; SIGPIPE is blocked in that thread around each
// frame's writes (and a pending one consumed), so an ffmpeg that dies early gives
// EPIPE here and its own error in the message, never a killed process.
#include "render/animation.hpp"
#include "framework/core/error.hpp"
#include "framework/core/temp_file.hpp"
#include "render/labels.hpp"
#include "render/sphere_figure.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <oneapi/tbb/info.h>
#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

extern char** environ;

namespace poltrack::render {
namespace fs = std::filesystem;

namespace {

using Rgb = std::array<std::uint8_t, 3>;
// The sphere figure's colors (figures.cpp).
constexpr Rgb kInputColor = kInputSopColor, kOutputColor = kOutputSopColor;
// Darker rims that set the current markers off from their own trajectories.
constexpr Rgb kInputRim{0, 70, 0}, kOutputRim{100, 0, 0};
// Marker diameters in units of view.point_size: the current input and output are
// discs, the targets rings with room for the current output's disc inside.
constexpr double kCurrentScale = 3.0, kTargetScale = 5.0;

std::size_t periods_of(const TraceFile& t) { return t.s_out.size(); }

// What is wrong with the trace or the options for rendering frames, or "".
std::string frame_problem(const TraceFile& t, const AnimationOptions& opt) {
  const std::size_t n = periods_of(t);
  if (n == 0) return "the trace has no periods";
  if (t.s_in.size() != n || t.target.size() != n) return "the trace columns have different lengths";
  if (opt.frames < 1) return "frames must be at least 1 (got " + std::to_string(opt.frames) + ")";
  if (opt.trail < 0) return "trail must be 0 (all periods) or positive (got " + std::to_string(opt.trail) + ")";
  const SphereView& v = opt.view;
  if (v.width <= 0 || v.height <= 0)
    return "image size " + std::to_string(v.width) + "x" + std::to_string(v.height) + " must be positive";
  if (v.samples < 1) return "samples must be at least 1";
  if (!(v.point_size > 0) || !std::isfinite(v.point_size)) return "point size must be positive";
  return {};
}

// What is wrong for encoding the MP4, or "".
std::string video_problem(const TraceFile& t, const AnimationOptions& opt) {
  if (std::string p = frame_problem(t, opt); !p.empty()) return p;
  if (opt.fps < 1 || opt.fps > 240) return "fps must be in 1..240 (got " + std::to_string(opt.fps) + ")";
  if (opt.threads < 0) return "threads must be 0 (all cores) or positive (got " + std::to_string(opt.threads) + ")";
  if (opt.view.width % 2 != 0 || opt.view.height % 2 != 0)
    return "image size " + std::to_string(opt.view.width) + "x" + std::to_string(opt.view.height) +
           " is odd: H.264 yuv420p needs an even width and height (sizes are not rounded)";
  return {};
}

// A marker of `diameter_px` pixels centred on p's projection — a filled disc, or
// a ring one point wide — as a cluster of the view's points. Not PointSet::size or
// ::ring: render_sphere draws bigger discs first, which would put the current
// marker under its own trail, and its rings are thinner than one point. The offsets
// lie in the screen plane, so the marker is round everywhere and stays on p's side
// of the sphere.
std::vector<Stokes> marker(const SphereView& view, const Stokes& p, double diameter_px, bool ring) {
  // Screen axes and pixels per radius, from project() itself.
  const Projected o = project(view, Stokes::Zero());
  Stokes right, up;
  for (int i = 0; i < 3; ++i) {
    const Projected q = project(view, Stokes::Unit(i));
    right[i] = q.x - o.x;
    up[i] = o.y - q.y;
  }
  const double scale = right.norm();
  right /= scale;
  up /= scale;
  const double r = 0.5 * view.point_size;      // one point's radius, px
  const double reach = 0.5 * diameter_px - r;  // outermost ring of centres, px
  std::vector<Stokes> pts;
  if (!ring || reach <= 0) pts.push_back(p);
  if (reach <= 0) return pts;
  const int rings = ring ? 1 : static_cast<int>(std::ceil(reach / (0.8 * r)));
  for (int j = 1; j <= rings; ++j) {
    const double rho = reach * j / rings;
    const int m = std::max(6, static_cast<int>(std::ceil(2 * std::numbers::pi * rho / (0.8 * r))));
    for (int i = 0; i < m; ++i) {
      const double phi = 2 * std::numbers::pi * i / m;
      pts.push_back(p + (rho / scale) * (std::cos(phi) * right + std::sin(phi) * up));
    }
  }
  return pts;
}

[[noreturn]] void fail_mp4(const fs::path& mp4, const std::string& what) {
  throw std::runtime_error(mp4.string() + ": " + what);
}

// The first executable `name` in PATH (an empty entry is the current folder).
std::optional<fs::path> find_on_path(const std::string& name) {
  const char* env = std::getenv("PATH");
  const std::string path = env ? env : "/usr/local/bin:/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= path.size()) {
    std::size_t end = path.find(':', start);
    if (end == std::string::npos) end = path.size();
    const std::string dir = path.substr(start, end - start);
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / name;
    struct stat st {};
    if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(candidate.c_str(), X_OK) == 0)
      return candidate;
    start = end + 1;
  }
  return std::nullopt;
}

struct Fd {
  int fd = -1;
  Fd() = default;
  explicit Fd(int f) : fd(f) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() { reset(); }
  void reset() {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
};

// The last `max_lines` non-empty lines of what ffmpeg wrote on stderr.
std::string stderr_tail(int fd, int max_lines = 6) {
  std::string text;
  if (::lseek(fd, 0, SEEK_SET) == 0) {
    char buf[4096];
    for (ssize_t got; (got = ::read(fd, buf, sizeof buf)) != 0;) {
      if (got < 0) {
        if (errno == EINTR) continue;
        break;
      }
      text.append(buf, static_cast<std::size_t>(got));
    }
  }
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find_first_of("\r\n", start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    if (line.find_first_not_of(" \t") != std::string::npos) lines.push_back(std::move(line));
    start = end + 1;
  }
  std::string out;
  const std::size_t first = lines.size() > static_cast<std::size_t>(max_lines) ? lines.size() - max_lines : 0;
  for (std::size_t i = first; i < lines.size(); ++i) out += (out.empty() ? "" : "\n  ") + lines[i].substr(0, 500);
  return out;
}

// ffmpeg closed its input (EPIPE): the error to report is ffmpeg's own.
struct InputClosed {};

// Blocks SIGPIPE in this thread while alive; consumes a SIGPIPE that the writes
// raised (and that was not pending before) when it goes away.
class SigpipeBlock {
 public:
  SigpipeBlock() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &set_, &old_);
    sigset_t pending;
    sigemptyset(&pending);
    was_pending_ = sigpending(&pending) == 0 && sigismember(&pending, SIGPIPE) == 1;
  }
  ~SigpipeBlock() {
    if (raised && !was_pending_) {
      const timespec zero{0, 0};
      while (sigtimedwait(&set_, nullptr, &zero) == -1 && errno == EINTR) {
      }
    }
    pthread_sigmask(SIG_SETMASK, &old_, nullptr);
  }
  SigpipeBlock(const SigpipeBlock&) = delete;
  SigpipeBlock& operator=(const SigpipeBlock&) = delete;
  bool raised = false;

 private:
  sigset_t set_, old_;
  bool was_pending_ = false;
};

// Writes all of `data` to the pipe; throws InputClosed on EPIPE.
void write_all(int fd, const std::vector<std::uint8_t>& data) {
  SigpipeBlock block;
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t w = ::write(fd, data.data() + done, data.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      if (errno == EPIPE) {
        block.raised = true;
        throw InputClosed{};
      }
      throw std::system_error(errno, std::generic_category(), "writing frames to ffmpeg");
    }
    done += static_cast<std::size_t>(w);
  }
}

// Waits for the child; its wait status.
int wait_child(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return status;
}

}  // namespace

int animation_frame_count(const TraceFile& t, const AnimationOptions& opt) {
  const std::size_t n = periods_of(t);
  if (opt.frames < 1) return 0;
  return static_cast<int>(std::min<std::size_t>(n, static_cast<std::size_t>(opt.frames)));
}

std::size_t animation_frame_period(const TraceFile& t, const AnimationOptions& opt, int k) {
  const std::size_t n = static_cast<std::size_t>(animation_frame_count(t, opt));
  if (k < 0 || static_cast<std::size_t>(k) >= n)
    throw Error(ErrorCategory::bad_input,
                "animation_frame_period: frame " + std::to_string(k) + " out of range [0, " + std::to_string(n) + ")");
  // Frame k ends at period floor((k+1) N / n) - 1: strictly increasing as n <= N.
  return (static_cast<std::size_t>(k) + 1) * periods_of(t) / n - 1;
}

// "t = 12.3 µs, period 123": where frame's period is in the trial.
std::string frame_stamp(const TraceFile& t, std::size_t i) {
  const double us = t.t_s[i] * 1e6;
  return fmt::format("t = {} µs, period {}", rounded(us, 5),
                     i < t.period.size() ? t.period[i] : static_cast<std::int64_t>(i));
}

Image render_animation_frame(const TraceFile& t, const AnimationOptions& opt, int k) {
  if (const std::string p = frame_problem(t, opt); !p.empty())
    throw Error(ErrorCategory::bad_input, "render_animation_frame: " + p);
  const std::size_t last = animation_frame_period(t, opt, k);
  const std::size_t first =
      opt.trail > 0 && last > static_cast<std::size_t>(opt.trail) ? last - static_cast<std::size_t>(opt.trail) : 0;

  const SphereView& v = opt.view;
  PointSet in{
      {t.s_in.begin() + static_cast<std::ptrdiff_t>(first), t.s_in.begin() + static_cast<std::ptrdiff_t>(last) + 1},
      kInputColor,
      true};
  PointSet out{
      {t.s_out.begin() + static_cast<std::ptrdiff_t>(first), t.s_out.begin() + static_cast<std::ptrdiff_t>(last) + 1},
      kOutputColor,
      false};
  const double current_px = kCurrentScale * v.point_size, rim_px = current_px + 3.0;
  auto current = [&](const Stokes& p, double px, Rgb c) {
    return PointSet{all_finite(p) ? marker(v, p, px, false) : std::vector<Stokes>{}, c, false};
  };
  // Targets on top, as rings: a tracked output sits inside its target's ring.
  PointSet targets{{}, kTargetColor, false};
  const double target_px = kTargetScale * v.point_size;
  for (std::size_t i = first; i <= last; ++i) {
    const Stokes& g = t.target[i];
    if (!all_finite(g)) continue;
    if (i > first && all_finite(t.target[i - 1]) && (g - t.target[i - 1]).norm() < 1e-12) continue;
    const auto m = marker(v, g, target_px, true);
    targets.points.insert(targets.points.end(), m.begin(), m.end());
  }
  Image img = render_sphere(
      v, {in, out, current(t.s_in[last], rim_px, kInputRim), current(t.s_in[last], current_px, kInputColor),
          current(t.s_out[last], rim_px, kOutputRim), current(t.s_out[last], current_px, kOutputColor), targets});
  SphereCaption caption = opt.caption;
  caption.stamp = frame_stamp(t, last);
  draw_caption(img, v, caption);
  return img;
}

void render_animation(const TraceFile& t, const AnimationOptions& opt, const fs::path& mp4) {
  if (const std::string p = video_problem(t, opt); !p.empty()) fail_mp4(mp4, p);
  const int frames = animation_frame_count(t, opt);
  const std::optional<fs::path> ffmpeg = find_on_path("ffmpeg");
  if (!ffmpeg) fail_mp4(mp4, "ffmpeg not found on PATH (install the Debian package ffmpeg)");

  const fs::path dir = mp4.has_parent_path() ? mp4.parent_path() : fs::path(".");
  const fs::path tmp = temp_path_for(dir / mp4.filename());
  auto remove_tmp = [&] {
    std::error_code ec;
    fs::remove(tmp, ec);
  };
  {
    std::ofstream probe(tmp, std::ios::binary | std::ios::trunc);
    if (!probe) fail_mp4(mp4, "cannot create " + tmp.string());
  }

  // ffmpeg's stderr goes to a memory file, read back on failure (no pipe to drain).
  Fd err(::memfd_create("poltrack-ffmpeg-stderr", MFD_CLOEXEC));
  int fds[2];
  if (err.fd < 0 || ::pipe2(fds, O_CLOEXEC) != 0) {
    const int e = errno;
    remove_tmp();
    fail_mp4(mp4, std::string("cannot create the pipe to ffmpeg: ") + std::strerror(e));
  }
  Fd read_end(fds[0]), write_end(fds[1]);

  const std::string size = std::to_string(opt.view.width) + "x" + std::to_string(opt.view.height);
  const std::string fps = std::to_string(opt.fps);
  const std::vector<std::string> args = {
      ffmpeg->string(), "-hide_banner", "-nostdin", "-loglevel",  "error", "-f",        "rawvideo", "-pixel_format",
      "rgb24",          "-video_size",  size,       "-framerate", fps,     "-i",        "pipe:0",   "-an",
      "-c:v",           "libx264",      "-preset",  "medium",     "-crf",  "18",        "-pix_fmt", "yuv420p",
      "-movflags",      "+faststart",   "-f",       "mp4",        "-y",    tmp.string()};
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, read_end.fd, STDIN_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, err.fd, STDERR_FILENO);
  // The child starts with default signal handling and an empty mask, whatever this thread has.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  const int spawn_error = ::posix_spawn(&pid, ffmpeg->c_str(), &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  read_end.reset();
  if (spawn_error != 0) {
    remove_tmp();
    fail_mp4(mp4, "cannot start " + ffmpeg->string() + ": " + std::strerror(spawn_error));
  }

  // Render in parallel, write in order; at most `tokens` frames in memory.
  const int threads = opt.threads > 0 ? opt.threads : std::max(1, tbb::info::default_concurrency());
  const std::size_t tokens = 2 * static_cast<std::size_t>(threads);
  bool input_closed = false;
  int written = 0;
  // Frames pass between the stages as indices into buffers owned here: at most
  // `tokens` are in flight, so frame k's buffer is k mod tokens. (A frame passed by
  // value is not freed by oneTBB when the pipeline is cancelled: ffmpeg failing
  // leaked the frames in flight.)
  std::vector<std::vector<std::uint8_t>> ring(tokens);
  const auto slot = [&](int k) { return static_cast<std::size_t>(k) % tokens; };
  try {
    tbb::task_arena arena(threads);
    arena.execute([&] {
      int next = 0;
      tbb::parallel_pipeline(tokens,
                             tbb::make_filter<void, int>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control& fc) {
                               if (next >= frames) {
                                 fc.stop();
                                 return 0;
                               }
                               return next++;
                             }) & tbb::make_filter<int, int>(tbb::filter_mode::parallel, [&](int k) {
                               const Image img = render_animation_frame(t, opt, k);
                               std::vector<std::uint8_t>& rgb = ring[slot(k)];
                               rgb.resize(static_cast<std::size_t>(img.width) * img.height * 3);
                               for (std::size_t i = 0, n = rgb.size() / 3; i < n; ++i)
                                 std::memcpy(&rgb[3 * i], &img.rgba[4 * i], 3);
                               return k;
                             }) & tbb::make_filter<int, void>(tbb::filter_mode::serial_in_order, [&](int k) {
                               write_all(write_end.fd, ring[slot(k)]);
                               ++written;
                             }));
    });
  } catch (const InputClosed&) {
    input_closed = true;
  } catch (...) {
    // Our own failure: stop ffmpeg rather than let it encode a partial video.
    ::kill(pid, SIGKILL);
    write_end.reset();
    wait_child(pid);
    remove_tmp();
    try {
      throw;
    } catch (const std::exception& e) {
      fail_mp4(mp4, e.what());
    }
  }
  write_end.reset();  // EOF: ffmpeg finishes the file
  const int status = wait_child(pid);

  std::string problem;
  if (status == -1)
    problem = "cannot wait for ffmpeg";
  else if (WIFSIGNALED(status))
    problem = "ffmpeg was killed by signal " + std::to_string(WTERMSIG(status));
  else if (WIFEXITED(status) && WEXITSTATUS(status) != 0)
    problem = "ffmpeg exited with status " + std::to_string(WEXITSTATUS(status));
  else if (input_closed)
    problem = "ffmpeg stopped reading after " + std::to_string(written) + " of " + std::to_string(frames) + " frames";
  if (problem.empty()) {
    std::error_code ec;
    const auto bytes = fs::file_size(tmp, ec);
    if (ec || bytes == 0) problem = "ffmpeg wrote no video";
  }
  if (!problem.empty()) {
    remove_tmp();
    const std::string tail = stderr_tail(err.fd);
    fail_mp4(mp4, problem + (tail.empty() ? "" : ":\n  " + tail));
  }
  std::error_code ec;
  fs::rename(tmp, mp4, ec);
  if (ec) {
    remove_tmp();
    fail_mp4(mp4, "cannot rename " + tmp.string() + ": " + ec.message());
  }
}

}  // namespace poltrack::render
