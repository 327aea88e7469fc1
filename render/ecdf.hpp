// Recovery after target changes as empirical distribution functions (COCO-style runtime
// distributions), from a results folder's recovery.csv (never re-runs a simulation),
// drawn with PLplot (pngcairo).
//
// recovery.csv: variant,point,<axis columns>,strategy,strategy_name,oracle,threshold,
// periods,recovered,events — one row per (point, strategy, threshold, n) at the n where
// the cumulative count changes, ascending: `recovered` target changes had their chord
// below `threshold` within <= n periods of the change, of `events` changes in all the
// strategy's trials. A strategy without target changes has one row with empty periods
// and recovered = events = 0 (one that never recovered: empty periods, recovered 0).
//
// Figure per (point, threshold): x = periods after the change n, log axis from 1 (n = 0
// counts at 1) to the largest n (at least 10); y = recovered / events within n periods, a
// staircase per strategy ending in a marker at its final fraction (below 1 when changes
// never recovered). The strategy named "oracle" is the reference: a thick black dashed
// line "<label> (oracle, reference)"; other oracle strategies get "(oracle)". Points
// without target changes give no figure. File: ecdf-<point>-recover<t>.png with
// the threshold's '.' as 'p' (0.1 -> recover0p1).
//
// Thread-safety: PLplot figures are serialized (see plplot_figure.hpp).
#pragma once

#include <filesystem>
#include <vector>

#include "framework/format/manifest.hpp"
#include "render/figure_format.hpp"

namespace poltrack::render {

// The plot area as fractions of the image (left, right, bottom, top; y from the bottom);
// its world window: x = log10(n) from 0 to (1 + kEcdfXMargin)·log10(max(largest n, 10)),
// y from kEcdfYRange[0] to kEcdfYRange[1]. Curve i (in order of first appearance in
// recovery.csv, the reference left out) is drawn in palette_color(i) (plplot_figure.hpp).
inline constexpr double kEcdfViewport[4] = {0.10, 0.96, 0.11, 0.87};
inline constexpr double kEcdfYRange[2] = {-0.03, 1.05};
inline constexpr double kEcdfXMargin = 0.05;

struct EcdfOptions {
  std::vector<double> thresholds;  // recovery thresholds of chord, as in recovery.csv; empty: its first
  int width = 900, height = 650;   // pixels
  std::vector<FigureFormat> formats{FigureFormat::png};  // a file of each
  // Recovery after the drift's transients: transient_recovery.csv (the same columns,
  // events are transients, times from each one's first disturbed period), figures
  // ecdf-<point>-transient<t>.png.
  bool transients = false;
};

// Writes the figures into out_dir (created if needed) and returns their paths (none when
// no point has target changes). `manifest` gives the axis units of the subtitle, and
// which axes are a strategy's own parameters (not the point's). Throws poltrack::Error (bad_input) for a bad size or a
// threshold that recovery.csv does not hold (listing those it does); std::runtime_error "file:line: what" for a missing
// or malformed recovery.csv (recovered > events, counts that decrease, periods not ascending or not a non-negative
// integer, ...), or "<png>: what" when a figure cannot be written.
std::vector<std::filesystem::path> render_ecdfs(const std::filesystem::path& results_dir, const Manifest& manifest,
                                                const EcdfOptions& opt, const std::filesystem::path& out_dir);

}  // namespace poltrack::render
