// Figures from a results folder alone (manifest.json and the traces it lists):
// never re-runs a simulation. One Poincaré-sphere figure per traced trial — the
// controller's input SOP in green, its output in red, the targets in black.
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
};

// Writes the figures and returns their paths.
std::vector<std::filesystem::path> render_results(const std::filesystem::path& results_dir, const RenderOptions& opt);

}  // namespace poltrack::render
