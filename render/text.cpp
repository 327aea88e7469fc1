#include "render/text.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#ifndef POLTRACK_FONT_PATH
#define POLTRACK_FONT_PATH "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
#endif

namespace poltrack::render {

std::filesystem::path find_label_font() {
  std::vector<std::filesystem::path> tried;
  if (const char* env = std::getenv("POLTRACK_FONT"); env && *env) tried.emplace_back(env);
  for (const char* p : {POLTRACK_FONT_PATH, "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                        "/usr/share/fonts/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf",
                        "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf", "/usr/local/share/fonts/DejaVuSans.ttf"})
    tried.emplace_back(p);
  std::string list;
  for (const auto& p : tried) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec)) return p;
    list += (list.empty() ? "" : ", ") + p.string();
  }
  throw std::runtime_error("render: no label font found (install fonts-dejavu-core or set POLTRACK_FONT); tried " +
                           list);
}

namespace {

struct Glyph {
  std::vector<std::uint8_t> cov;
  int w = 0, h = 0, left = 0, top = 0;  // top: rows above the baseline
  double advance = 0;
};

Glyph load(FT_Face face, char c, int px) {
  if (FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(px)) != 0)
    throw std::runtime_error("render: FreeType cannot set size");
  if (FT_Load_Char(face, static_cast<FT_ULong>(static_cast<unsigned char>(c)), FT_LOAD_RENDER) != 0)
    throw std::runtime_error(std::string("render: FreeType cannot render glyph '") + c + "'");
  const FT_GlyphSlot g = face->glyph;
  Glyph out;
  out.w = static_cast<int>(g->bitmap.width);
  out.h = static_cast<int>(g->bitmap.rows);
  out.left = g->bitmap_left;
  out.top = g->bitmap_top;
  out.advance = g->advance.x / 64.0;
  out.cov.resize(static_cast<std::size_t>(out.w) * out.h);
  for (int y = 0; y < out.h; ++y)
    for (int x = 0; x < out.w; ++x) out.cov[y * out.w + x] = g->bitmap.buffer[y * g->bitmap.pitch + x];
  return out;
}

}  // namespace

void draw_axis_label(Image& img, const std::string& subscript, double cx, double cy, int em,
                     std::array<std::uint8_t, 3> color) {
  const std::filesystem::path font = find_label_font();
  FT_Library lib = nullptr;
  if (FT_Init_FreeType(&lib) != 0) throw std::runtime_error("render: cannot initialise FreeType");
  FT_Face face = nullptr;
  if (FT_New_Face(lib, font.c_str(), 0, &face) != 0) {
    FT_Done_FreeType(lib);
    throw std::runtime_error("render: FreeType cannot open font " + font.string());
  }
  // Pen positions relative to the baseline origin; the subscript is 65% high, 0.22 em down.
  struct Placed {
    Glyph g;
    int x0, y0;  // top-left of the bitmap, baseline at y = 0
  };
  std::vector<Placed> placed;
  try {
    double pen = 0;
    Glyph s = load(face, 'S', em);
    placed.push_back({s, static_cast<int>(std::lround(pen)) + s.left, -s.top});
    pen += s.advance;
    const int sub_px = std::max(6, static_cast<int>(std::lround(0.65 * em)));
    const int drop = static_cast<int>(std::lround(0.22 * em));
    for (char c : subscript) {
      Glyph d = load(face, c, sub_px);
      placed.push_back({d, static_cast<int>(std::lround(pen)) + d.left, drop - d.top});
      pen += d.advance;
    }
  } catch (...) {
    FT_Done_Face(face);
    FT_Done_FreeType(lib);
    throw;
  }
  FT_Done_Face(face);
  FT_Done_FreeType(lib);

  int x_min = 1 << 30, x_max = -(1 << 30), y_min = 1 << 30, y_max = -(1 << 30);
  for (const auto& p : placed) {
    if (p.g.w == 0 || p.g.h == 0) continue;
    x_min = std::min(x_min, p.x0);
    x_max = std::max(x_max, p.x0 + p.g.w);
    y_min = std::min(y_min, p.y0);
    y_max = std::max(y_max, p.y0 + p.g.h);
  }
  if (x_min > x_max) return;
  const int ox = static_cast<int>(std::lround(cx - 0.5 * (x_min + x_max)));
  const int oy = static_cast<int>(std::lround(cy - 0.5 * (y_min + y_max)));
  for (const auto& p : placed)
    for (int y = 0; y < p.g.h; ++y)
      for (int x = 0; x < p.g.w; ++x) {
        const int X = ox + p.x0 + x, Y = oy + p.y0 + y;
        if (X < 0 || Y < 0 || X >= img.width || Y >= img.height) continue;
        const int a = p.g.cov[y * p.g.w + x];
        if (a == 0) continue;
        std::uint8_t* px = img.at(X, Y);
        for (int k = 0; k < 3; ++k) px[k] = static_cast<std::uint8_t>((px[k] * (255 - a) + color[k] * a + 127) / 255);
      }
}

}  // namespace poltrack::render
