// Axis labels rasterized with FreeType and composited onto an Image.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>

#include "render/image.hpp"

namespace poltrack::render {

// The label font: POLTRACK_FONT (environment) if set, else the path compiled in
// (POLTRACK_FONT_PATH), else a few usual DejaVu Sans locations. Throws
// std::runtime_error listing the paths tried when none exists.
std::filesystem::path find_label_font();

// Draws "S" followed by `subscript` as a subscript (e.g. S with a small 1), with
// its ink box centered on (cx, cy) in pixels, `em` pixels high, in `color`.
// Thread-safe (a FreeType library per call).
void draw_axis_label(Image& img, const std::string& subscript, double cx, double cy, int em,
                     std::array<std::uint8_t, 3> color);

}  // namespace poltrack::render
