// The paper's tracking-over-time figure from one trace, as a PNG drawn with PLplot
// (pngcairo device, no X server, never reads stdin).
//
// Five stacked panels share the time axis (µs): s1, s2, s3 of the output (blue) and
// the target (black) on [-1, 1]; the chord error |s_out − target| on its full scale
// [0, 2] with a dashed line at eps; and the chord error zoomed to [0, 2·eps]. In the
// chord panels rotation periods are small red markers, SGD periods small green ones
// (probe and other periods unmarked).
//
// Thread-safety: PLplot keeps global state (the current stream), so call this from one
// thread at a time; each call makes and ends its own plstream.
#pragma once

#include <filesystem>

#include "render/trace_file.hpp"

namespace poltrack::render {

// Writes `png` (width × height pixels) atomically: a temporary name in the same folder,
// then a rename. Throws std::runtime_error naming the file on failure (bad size, empty
// or inconsistent trace, eps not positive, folder not writable, pngcairo unavailable).
void render_timeseries(const TraceFile& t, double eps, const std::filesystem::path& png, int width, int height);

}  // namespace poltrack::render
