// How fast the drift plant moved the input SOP, from a results folder's traces (never
// re-runs a simulation), drawn with PLplot (pngcairo): the empirical distribution of the
// per-period speed |angle(s_in[k-1], s_in[k])| / T over every traced trial of a sweep
// point, one staircase per point.
//
// The drift does not depend on the strategy (common random numbers: every strategy of a
// point sees the same input SOPs in the same trial), so only the traces of the first
// strategy label listed for a point are read, each trial once; more strategies would
// count the same periods again.
//
// Figure sop-speeds.png: x = speed (rad/s) on a log10 axis, y = fraction of the point's
// periods with a speed <= x. A held SOP (speed 0) cannot sit on a log axis: those periods
// are counted, so a curve starts at its fraction at rest on the left edge, and the legend
// says "N% of periods at rest"; a point whose SOP never moved is a line at 1. The legend
// gives each point's median and 99th-percentile speed over all its periods (rest
// included, so they are where the curve crosses 0.5 and 0.99).
//
// Thread-safety: PLplot figures are serialized (see plplot_figure.hpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "framework/core/stokes.hpp"
#include "framework/format/manifest.hpp"
#include "render/figure_format.hpp"

namespace poltrack::render {

// The plot area as fractions of the image (left, right, bottom, top; y from the bottom)
// and its y range; curve i (points in ascending point index) is drawn in palette_color(i)
// (plplot_figure.hpp), each thinner than the one before (identical curves stay visible).
inline constexpr double kSopSpeedViewport[4] = {0.10, 0.96, 0.11, 0.87};
inline constexpr double kSopSpeedYRange[2] = {-0.03, 1.05};
// At most this many steps per curve: a trace may hold 10^6 periods, and the figure
// cannot show more than its width anyway (quantiles are drawn exactly, see the .cpp).
inline constexpr std::size_t kSopSpeedMaxSteps = 1000;
// A turn below this (rad) in one period is a held SOP: the rounding of a unit vector
// that was not moved is ~1e-16 rad, any drift worth plotting far above.
inline constexpr double kRestAngle = 1e-12;

struct SopSpeedOptions {
  int width = 900, height = 650;                         // pixels
  std::vector<FigureFormat> formats{FigureFormat::png};  // a file of each
};

// The speeds of one sweep point over its traced trials.
struct PointSpeeds {
  std::int64_t point = 0;
  std::string variant;         // "reproduction" of "0-reproduction"
  std::string label;           // the strategy whose traces were read
  std::vector<double> moving;  // the speeds above rest, rad/s, ascending
  std::int64_t at_rest = 0;    // periods with a turn under kRestAngle
  std::int64_t trials = 0;     // traces read
  double period_s = 0;         // the loop period T

  std::int64_t periods() const { return static_cast<std::int64_t>(moving.size()) + at_rest; }
  // The q-quantile (0 < q <= 1, nearest rank) over all periods, rest as 0; 0 when none.
  double quantile(double q) const;
};

// The SOP's speed from a to b in one period of `period_s` seconds (rad/s): their
// great-circle angle / period_s, 0 when the angle is under kRestAngle.
double sop_speed(const Stokes& a, const Stokes& b, double period_s);

// Per sweep point of `traces`, in ascending point index (as render_sop_speeds draws them):
// the speeds of the traces of the first label listed for it. Throws std::runtime_error naming the file for a
// malformed trace (read_trace), a trace name without its point, or a manifest without the
// point's loop period (config.points[P].period_s, else .period, else config's).
std::vector<PointSpeeds> collect_sop_speeds(const std::filesystem::path& results_dir, const Manifest& manifest,
                                            const std::vector<std::pair<std::string, std::string>>& traces);

// One figure, sop-speeds.png in out_dir (created if needed), from `traces`: (path
// relative to results_dir, "<point>-<variant>"), as the manifest lists them. The legend
// has "point P (variant)", the point's sweep-axis values (manifest config.points[P].axes
// with axis_units), its median and p99 speed and its fraction at rest. Returns the path
// written, empty when there are no traces. Throws poltrack::Error (bad_input) for a bad
// size; std::runtime_error as collect_sop_speeds, or "<png>: what" when the figure cannot
// be written.
std::vector<std::filesystem::path> render_sop_speeds(const std::filesystem::path& results_dir, const Manifest& manifest,
                                                     const std::vector<std::pair<std::string, std::string>>& traces,
                                                     const SopSpeedOptions& opt, const std::filesystem::path& out_dir);

}  // namespace poltrack::render
