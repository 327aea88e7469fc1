// The chord error against time, averaged over the traced trials, per sweep point: one
// line per strategy of the mean over its traced trials of each time bin's mean chord
// (the trace's periods in at most 200 bins), with a 95% BCa bootstrap band over the
// trials (bootstrap.hpp; none under 10 trials). Drawn for a point where a strategy has
// two traced trials or more (one trial's is its time-series figure). Each strategy in
// its own style (strategy_style.hpp).
//
// File: timeline-<point folder>.<format>.
//
// Thread-safety: PLplot figures are serialized (see plplot_figure.hpp).
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "framework/format/manifest.hpp"
#include "framework/format/trace_path.hpp"
#include "render/figure_format.hpp"

namespace poltrack::render {

struct TimelineOptions {
  int width = 900, height = 650;  // pixels
  int bins = 200;                 // time bins at most
  std::vector<FigureFormat> formats{FigureFormat::png};
};

// `traces`: the manifest's traces (relative path, parsed name). Writes the figures into
// out_dir and returns them. Throws std::runtime_error "file:line: what" for a malformed
// trace, "<file>: what" when a figure cannot be written.
std::vector<std::filesystem::path> render_timelines(const std::filesystem::path& results_dir, const Manifest& manifest,
                                                    const std::vector<std::pair<std::string, TracePath>>& traces,
                                                    const TimelineOptions& opt, const std::filesystem::path& out_dir);

}  // namespace poltrack::render
