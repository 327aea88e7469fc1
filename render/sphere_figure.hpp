// The Poincaré-sphere figure with its caption — title lines at the top left, a legend
// of what the point sets are, a time stamp at the top right — in each asked format:
// PNG from the GL rendering (sphere.hpp) with the caption rasterized over it, SVG and
// PDF drawn in 2D with PLplot from the same projection (text as text). Both draw the
// back hemisphere's circles, axes and points under the translucent sphere and the
// front ones over it; the vector drawing leaves out points closer than a third of a
// point's diameter to the last one drawn of their set (they would not show).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "render/figure_format.hpp"
#include "render/image.hpp"
#include "render/sphere.hpp"

namespace poltrack::render {

// The colours of a trial's point sets, in the sphere figure and the animation.
inline constexpr std::array<std::uint8_t, 3> kInputSopColor{0, 160, 0}, kOutputSopColor{220, 0, 0},
    kTargetColor{0, 0, 0};

struct SphereLegendEntry {
  std::string text;
  std::array<std::uint8_t, 3> color{0, 0, 0};
  bool ring = false;  // drawn as the set's hollow marker
};

struct SphereCaption {
  std::vector<std::string> title;  // lines, at the top left
  std::vector<SphereLegendEntry> legend;
  std::string stamp;  // at the top right (an animation frame's time)
};

// The legend of a trial's sets: input SOP, output SOP, target.
std::vector<SphereLegendEntry> trial_legend();

// The caption onto a rendered sphere image of `view`'s size.
void draw_caption(Image& img, const SphereView& view, const SphereCaption& caption);

// Writes `stem`.<extension> per format and returns the files. Throws poltrack::Error
// (bad_input) for a bad view, std::runtime_error naming the file when one cannot be
// written.
std::vector<std::filesystem::path> write_sphere_figure(const SphereView& view, const std::vector<PointSet>& sets,
                                                       const SphereCaption& caption,
                                                       const std::vector<FigureFormat>& formats,
                                                       const std::filesystem::path& stem);

}  // namespace poltrack::render
