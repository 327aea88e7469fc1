// The paper's tracking-over-time figure from one trace, drawn with PLplot (no X
// server, never reads stdin), in each asked format.
//
// Five stacked panels share the time axis (µs): s1, s2, s3 of the output (blue) and
// the target (black) on [-1, 1]; the chord error |s_out − target| on its full scale
// [0, 2]; and the chord error zoomed to [0, 2·eps] with a dashed line at eps, for a
// strategy that switches at eps (else zoomed to [0, 2·p99 of the chord]). In the chord
// panels rotation periods are small red markers, SGD periods small green ones (probe
// and other periods unmarked); the legend names only the phases the trace has.
//
// Thread-safety: PLplot figures are serialized (see plplot_figure.hpp).
#pragma once

#include <filesystem>

#include <optional>
#include <string>
#include <vector>

#include "render/figure_format.hpp"
#include "render/trace_file.hpp"

namespace poltrack::render {

struct TimeseriesOptions {
  int width = 900, height = 1100;  // pixels
  std::vector<FigureFormat> formats{FigureFormat::png};
  std::optional<double> eps;  // the strategy's switching threshold (chord), if it has one
  std::string title = "Tracking over time";
  std::vector<std::string> subtitle;  // e.g. the experiment, strategy, point and trial
};

// Writes `stem`.<extension> per format, each atomically (a temporary name in the same
// folder, then a rename), and returns the files. Throws std::runtime_error naming the
// file on failure (bad size, empty or inconsistent trace, eps not positive, folder not
// writable, device unavailable).
std::vector<std::filesystem::path> render_timeseries(const TraceFile& t, const TimeseriesOptions& opt,
                                                     const std::filesystem::path& stem);

}  // namespace poltrack::render
