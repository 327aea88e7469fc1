// What to draw of a results folder and how: a configuration's `render:` section
// (read by its `describe`, through config/schema.hpp) and the flags of `poltrack render`.
// Here, beside the names of what poltrack writes, so that render, which reads only
// files, takes the options as they are.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "framework/core/range.hpp"
#include "framework/format/results_layout.hpp"

namespace poltrack {

// The file formats a figure is written in, by their extension (results_layout.hpp): a
// PNG image, and SVG and PDF with text as text (not as outlines), for papers.
inline const std::vector<std::string>& figure_formats() {
  static const std::vector<std::string> formats(layout::kFigureFormats.begin(), layout::kFigureFormats.end());
  return formats;
}

// The sphere figure's off-screen OpenGL backends (render/gl_context.hpp), in the order
// `renderer: auto` tries them.
inline constexpr std::array<std::string_view, 2> kGlRenderers{"osmesa", "egl"};

inline std::vector<std::string> renderer_choices() {
  std::vector<std::string> c{"auto"};
  for (std::string_view r : kGlRenderers) c.emplace_back(r);
  return c;
}

// Figures `poltrack run` draws at the end from the results folder (render/), as
// `poltrack render` would. Not part of the configuration's identity.
struct FigureOptions {
  bool enabled = false;           // a `render:` section is present
  bool sphere = true;             // one Poincaré sphere per traced trial
  bool timeseries = true;         // the paper's time-series figure per traced trial
  std::int64_t size = 800;        // pixels
  double azimuth = 35.0;          // deg
  double elevation = 25.0;        // deg
  double point_size = 4.0;        // pixels
  std::int64_t samples = 4;       // supersampling per axis
  std::string renderer = "auto";  // the sphere's off-screen OpenGL: auto, or one of kGlRenderers
  bool comparison = true;         // a metric against each sweep axis, 95% CI bands, per strategy
  std::vector<std::string> metrics{"chord_mean", "track_chord_p99"};  // of the comparison figures
  bool distributions = true;                // each metric's distribution over the trials, per point and strategy
  bool heatmaps = true;                     // each metric over a two-axis sweep, a panel per strategy
  bool timelines = true;                    // the chord over time, mean over the traced trials, per point
  bool ecdf = true;                         // ECDF of periods-to-recover after target changes, per point
  bool speeds = true;                       // distribution of the drift's per-period SOP speed, per point
  bool report = true;                       // report.html: conditions, tables and every figure on one page
  bool animation = false;                   // an MP4 of each traced trial on the sphere (needs ffmpeg)
  std::int64_t frames = 300;                // of each animation
  std::int64_t fps = 30;                    // frames per second
  std::int64_t trail = 0;                   // periods of trajectory shown behind the current one; 0 = all
  std::vector<std::string> formats{"png"};  // of every figure (the animation is an MP4)
  std::string validate() const;
  template <class S>
  static void describe(S& s);
};

// As options (`render:`, and `poltrack render`'s flags; `enabled` is the section's presence).
template <class S>
void FigureOptions::describe(S& s) {
  s.flag("sphere", &FigureOptions::sphere, "one Poincaré-sphere figure per traced trial")
      .flag("timeseries", &FigureOptions::timeseries, "the paper's time-series figure per traced trial")
      .integer("size", &FigureOptions::size, "pixels", "image width and height", between(64, 8192))
      .number("azimuth", &FigureOptions::azimuth, "deg", "view azimuth from +S1 toward +S2", between(-360, 360))
      .number("elevation", &FigureOptions::elevation, "deg", "view elevation above the equator", between(-90, 90))
      .number("point_size", &FigureOptions::point_size, "pixels", "diameter of a plotted SOP", between(0.5, 64))
      .integer("samples", &FigureOptions::samples, "count", "supersampling per axis (1 = none)", between(1, 8))
      .choice("renderer", &FigureOptions::renderer, renderer_choices(),
              "the sphere's off-screen OpenGL: osmesa, egl (Mesa's surfaceless EGL), or auto: the first that works")
      .flag("comparison", &FigureOptions::comparison, "each metric against each sweep axis, a 95% CI band per strategy")
      .choices("metrics", &FigureOptions::metrics, {}, "metrics of the comparison figures (names as in summary.csv)")
      .flag("distributions", &FigureOptions::distributions,
            "each metric's distribution over the trials per sweep point, a box per strategy with its mean and 95% CI")
      .flag("heatmaps", &FigureOptions::heatmaps,
            "each metric's mean over the grid of a variant's two swept axes, a panel per strategy")
      .flag("timelines", &FigureOptions::timelines,
            "the chord error over time averaged over the traced trials, per point with two traced trials or more")
      .flag("report", &FigureOptions::report,
            "report.html in the results folder: the conditions, the summary and paired comparisons with their "
            "intervals, every figure and links to the files, offline")
      .flag("ecdf", &FigureOptions::ecdf, "ECDF of periods-to-recover after target changes, per sweep point")
      .flag("speeds", &FigureOptions::speeds,
            "the distribution of the drift's per-period SOP speed over the traced trials, one curve per sweep point")
      .flag("animation", &FigureOptions::animation, "an MP4 of each traced trial on the sphere (ffmpeg)")
      .integer("frames", &FigureOptions::frames, "count", "frames of each animation", between(1, 100000))
      .integer("fps", &FigureOptions::fps, "1/s", "animation frames per second", between(1, 240))
      .integer("trail", &FigureOptions::trail, "periods", "trajectory shown behind the current period (0 = all)",
               between(0, 1e9))
      .choices("formats", &FigureOptions::formats, figure_formats(),
               "file formats of every figure (the animation is an MP4)")
      .cli_name("metrics", "metric")
      .cli_name("formats", "format");
}

}  // namespace poltrack
