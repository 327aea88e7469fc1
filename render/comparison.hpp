// Comparison figures from a results folder's summary.csv (never re-runs a simulation):
// a metric's mean against a sweep axis, one line per strategy label with its 95%
// confidence interval of the mean as a translucent band, drawn with PLplot (pngcairo).
//
// One figure per (variant, sweep axis with at least two distinct values in that variant,
// metric): comparison-<variant>-<axis>-<metric>.png. The axis is a scenario axis
// (`drift.speed`) or a strategy-parameter axis (`h.eps`, whose strategies are labelled
// `h[eps=...]`: those rows make one line "h"; strategies without the axis are left out
// of that figure). Other scenario axes that vary in the variant split the lines
// ("label, other=value"). Values that are not all numbers are categories in sweep order.
// Oracle strategies get "(oracle)" in the legend (unless their label says so already).
// Undefined means (nan) leave a gap in their line; undefined CI ends leave out the band
// there.
//
// Thread-safety: PLplot figures are serialized (see plplot_figure.hpp).
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "framework/format/manifest.hpp"
#include "render/figure_format.hpp"

namespace poltrack::render {

enum class AxisScale { automatic, linear, log };

// The plot area as fractions of the image (left, right, bottom, top; y from the bottom).
inline constexpr double kComparisonViewport[4] = {0.11, 0.97, 0.11, 0.87};
// Opacity of the CI bands; line i (in order of first appearance in summary.csv) is drawn
// in palette_color(i) (plplot_figure.hpp), its band in that color at this opacity.
inline constexpr double kComparisonBandAlpha = 0.22;

struct ComparisonOptions {
  std::vector<std::string> metrics{"chord_mean", "track_chord_p99"};
  std::vector<std::string> axes;  // sweep axes to draw against; empty: every axis with >= 2 values
  int width = 900, height = 650;  // pixels
  std::vector<FigureFormat> formats{FigureFormat::png};  // a file of each
  // automatic: x log when every x > 0 and max/min >= 10; y log when every mean and CI low
  // is > 0 and they span at least 10×. Forcing log on values that are not all positive is
  // an error (CI lows <= 0 are cut at the bottom of the plot).
  AxisScale x_scale = AxisScale::automatic, y_scale = AxisScale::automatic;
};

// Writes the figures into out_dir (created if needed) and returns their paths, empty when
// no axis has two values. `manifest` is the folder's: its metrics (and uncensored
// properties) are the valid metrics, with their units; its axes the axis columns; its
// axis units the x labels' units; its strategies' own sweep values which axes are a
// strategy's parameters (a manifest without them: none is).
// Throws poltrack::Error (bad_input) for an unknown metric (listing the valid ones) or axis, a bad size
// or a log scale forced on non-positive values; std::runtime_error "file:line: what" for
// a missing or malformed summary.csv (a results-folder error), or "<png>: what" when a
// figure cannot be written.
// The manifest's units of the sweep axes (axis_units), by axis; empty ones left out.
std::map<std::string, std::string> axis_units_of(const Manifest& manifest);

std::vector<std::filesystem::path> render_comparisons(const std::filesystem::path& results_dir,
                                                      const Manifest& manifest, const ComparisonOptions& opt,
                                                      const std::filesystem::path& out_dir);

}  // namespace poltrack::render
