// Figures from a results folder alone (manifest.json and the traces it lists):
// never re-runs a simulation. Per traced trial: a Poincaré-sphere figure (the
// controller's input SOP in green, its output in red, the targets in black) and
// the paper's time-series figure (s1, s2, s3 of output and target; the chord
// error on a full and a zoomed scale with the strategy's eps; rotation and SGD
// periods marked).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <vector>

#include "sphere.hpp"

namespace poltrack::render {

// The results folder is missing, malformed, or holds nothing to draw.
struct ResultsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RenderOptions {
  std::optional<std::int64_t> trial;  // only this trial's traces
  std::filesystem::path out;          // default: RESULTS_DIR/figures
  SphereView view;
  bool sphere = true;       // one Poincaré sphere per traced trial
  bool timeseries = true;   // the paper's time-series figure per traced trial
  int timeseries_width = 900, timeseries_height = 1100;  // pixels
};

// Writes the figures and returns their paths.
std::vector<std::filesystem::path> render_results(const std::filesystem::path& results_dir, const RenderOptions& opt);

}  // namespace poltrack::render
