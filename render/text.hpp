// Text rasterized with FreeType and composited onto an Image: the sphere's axis labels,
// its caption and the animation's time stamp.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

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

enum class TextAlign { left, center, right };

// Width in pixels of UTF-8 `text` at `em` pixels (malformed bytes are U+FFFD).
double text_width(std::string_view text, int em);

// Draws UTF-8 `text` `em` pixels high with its baseline at y = `baseline`, starting at,
// centred on or ending at x by `align`. Thread-safe.
void draw_text(Image& img, std::string_view text, double x, double baseline, int em, TextAlign align,
               std::array<std::uint8_t, 3> color);

}  // namespace poltrack::render
