// An RGBA8 image in memory, rows top to bottom, and PNG output (libpng).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace poltrack::render {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // width * height * 4, row 0 at the top
  std::uint8_t* at(int x, int y) { return &rgba[4 * (static_cast<std::size_t>(y) * width + x)]; }
  const std::uint8_t* at(int x, int y) const { return &rgba[4 * (static_cast<std::size_t>(y) * width + x)]; }
};

// Writes an 8-bit RGBA PNG atomically (temporary name, then rename); throws
// std::runtime_error naming the file on failure.
void write_png(const std::filesystem::path& path, const Image& image);
// Reads an 8-bit PNG (RGB or RGBA) back, for tests; throws on a missing or corrupt file.
Image read_png(const std::filesystem::path& path);

}  // namespace poltrack::render
