// Figures from a results folder alone (manifest.json, the traces and the CSV exports
// it lists): never re-runs a simulation. Per traced trial: a Poincaré-sphere figure
// (the controller's input SOP in green, its output in red, the targets in black), the
// paper's time-series figure, and on request an MP4 animation. Per experiment: a
// comparison figure per metric and sweep axis (95% CI bands per strategy), an ECDF
// of periods-to-recover per sweep point (the oracle as reference), and the distribution
// of the input SOP's per-period speed over the traced trials, one curve per sweep point.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "framework/format/figure_options.hpp"
#include "render/animation.hpp"
#include "render/comparison.hpp"
#include "render/distribution.hpp"
#include "render/ecdf.hpp"
#include "render/heatmap.hpp"
#include "render/report.hpp"
#include "render/sop_speeds.hpp"
#include "render/sphere.hpp"
#include "render/timeline.hpp"

#include "framework/core/error.hpp"

namespace poltrack::render {

// The results folder is missing, malformed, or holds nothing to draw.
struct ResultsError : Error {
  explicit ResultsError(const std::string& what) : Error(ErrorCategory::bad_input, what) {}
};

struct RenderOptions {
  std::optional<std::int64_t> trial;  // only this trial's figures (no comparison, ECDF or SOP speeds)
  std::filesystem::path out;          // default: RESULTS_DIR/figures
  FigureOptions figures;              // which figures, and their view, size and animation
  bool nothing_is_error = true;       // a folder with nothing to draw throws (the run's render: section only notes it)
  OptionUnits units;                  // of the report's conditions (report.hpp)
};

struct RenderReport {
  std::vector<std::filesystem::path> files;  // written
  std::vector<std::string> notes;            // figures asked for that this folder has no data for
  std::filesystem::path page;                // report.html when written
};

// Writes the figures, then (figures.report) report.html: into the results folder, or
// with `out` beside the figures in it. Throws ResultsError when the folder is missing or malformed or
// holds nothing to draw.
RenderReport render_results(const std::filesystem::path& results_dir, const RenderOptions& opt);

}  // namespace poltrack::render
