// An MP4 animation of one trial's trace on the Poincaré sphere, in the manner of
// the video accompanying Garcia & Amaral's paper: frame k shows the controller's
// input SOP trajectory (green line) and its output (red) up to frame k's period,
// the current input and output as larger discs, and the targets as black rings
// (a tracked output sits inside its target's ring).
//
// Frames are rendered in parallel (oneTBB; render_sphere is thread-safe) and piped
// in order, as raw RGB24, to `ffmpeg` (found on PATH, started without a shell),
// which encodes H.264 yuv420p into an MP4 with the index at the front
// (+faststart). The video is written under a temporary name in the same folder
// and renamed when ffmpeg succeeds, so the target path never holds a half-written
// file. Only a few frames per thread are in memory at any time.
#pragma once

#include <filesystem>

#include "render/image.hpp"
#include "render/sphere.hpp"
#include "render/sphere_figure.hpp"
#include "render/trace_file.hpp"

namespace poltrack::render {

struct AnimationOptions {
  // Size, azimuth, elevation, point size, supersampling; width and height even for
  // the MP4. 2x2 supersampling by default, not the figure's 4x4: a frame costs a
  // quarter of the time and H.264 yuv420p would blur the finer detail away.
  SphereView view{.samples = 2};
  int frames = 300;       // frames in the video; a trace of fewer periods gives one frame per period
  int fps = 30;           // frames per second, 1..240
  int trail = 0;          // periods of trajectory shown behind the current period; 0 = all since the start
  int threads = 0;        // frame-rendering threads, 0 = all cores
  SphereCaption caption;  // title and legend of every frame; its stamp is the frame's time
};

// Frames the video of `t` has: min(opt.frames, periods of the trace).
int animation_frame_count(const TraceFile& t, const AnimationOptions& opt);

// Index (into the trace's rows) of frame k's current period, for k in
// [0, animation_frame_count): the periods are spread evenly over the frames and
// the last frame ends at the trace's last period.
std::size_t animation_frame_period(const TraceFile& t, const AnimationOptions& opt, int k);

// Frame k: the sphere with the periods of the trail ending at frame k's period —
// input SOP (green, points joined by a line), output (red) — the current input
// and output as discs three point sizes across with a darker rim, and the
// trail's targets as black rings five point sizes across (drawn last, hollow:
// the current output shows inside); the caption's title and legend, and at the top
// right the frame's time ("t = 12.3 µs, period 123").
// Throws poltrack::Error (bad_input) for an empty or ragged trace, bad options or k
// out of range. Thread-safe.
Image render_animation_frame(const TraceFile& t, const AnimationOptions& opt, int k);

// Renders every frame and encodes the MP4 at `mp4` (replaced only on success).
// Throws std::runtime_error naming the file when: the trace is empty, an option
// is out of range (frames < 1, fps not in 1..240, trail or threads negative, odd
// width or height — H.264 yuv420p needs even sizes, they are rejected, not
// rounded), ffmpeg is not on PATH, ffmpeg exits non-zero (the message ends with
// the last lines of its stderr), or the file cannot be written. On failure no
// temporary file is left and an existing file at `mp4` is untouched.
void render_animation(const TraceFile& t, const AnimationOptions& opt, const std::filesystem::path& mp4);

}  // namespace poltrack::render
