// A map of a two-axis sweep: for a variant in which exactly two scenario axes take two
// values or more, one panel per strategy of the metric's mean over the grid of their
// values (summary.csv), the panels sharing one colour scale (logarithmic when every
// mean is positive and they span a factor of 10) with its bar at the right; each cell
// holds its rounded mean, a cell the sweep did not run is grey. Values are categories in
// numeric order (sweep order when they are not all numbers).
//
// File: heatmap-<variant>-<x axis>-<y axis>-<metric>.<format>.
//
// Thread-safety: PLplot figures are serialized (see plplot_figure.hpp).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "framework/format/manifest.hpp"
#include "render/figure_format.hpp"

namespace poltrack::render {

struct HeatmapOptions {
  std::vector<std::string> metrics{"chord_mean"};  // summary.csv's M_mean columns
  int width = 900;                                 // pixels; the height grows with the panels
  std::vector<FigureFormat> formats{FigureFormat::png};
};

// Writes the figures into out_dir and returns them (none when no variant has two
// axes). Throws std::runtime_error "file:line: what" for a malformed summary.csv (a
// metric it lacks included), "<file>: what" when a figure cannot be written.
std::vector<std::filesystem::path> render_heatmaps(const std::filesystem::path& results_dir, const Manifest& manifest,
                                                   const HeatmapOptions& opt, const std::filesystem::path& out_dir);

}  // namespace poltrack::render
