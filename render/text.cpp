#include "render/text.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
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

Glyph load(FT_Face face, char32_t c, int px) {
  if (FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(px)) != 0)
    throw std::runtime_error("render: FreeType cannot set size");
  if (FT_Load_Char(face, static_cast<FT_ULong>(c), FT_LOAD_RENDER) != 0)
    throw std::runtime_error("render: FreeType cannot render glyph U+" + std::to_string(static_cast<unsigned>(c)));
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
    Glyph s = load(face, U'S', em);
    placed.push_back({s, static_cast<int>(std::lround(pen)) + s.left, -s.top});
    pen += s.advance;
    const int sub_px = std::max(6, static_cast<int>(std::lround(0.65 * em)));
    const int drop = static_cast<int>(std::lround(0.22 * em));
    for (char c : subscript) {
      Glyph d = load(face, static_cast<unsigned char>(c), sub_px);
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

namespace {

// The length of the UTF-8 sequence that starts with byte b, 0 when none does.
int sequence_length(unsigned char b) {
  if (b < 0x80) return 1;
  if ((b >> 5) == 0x6) return 2;
  if ((b >> 4) == 0xE) return 3;
  return (b >> 3) == 0x1E ? 4 : 0;
}

// The code point of the n-byte sequence at text[i], none when it is malformed.
std::optional<char32_t> decode(std::string_view text, std::size_t i, int n) {
  const auto b = static_cast<unsigned char>(text[i]);
  char32_t c = n == 1 ? b : b & (0x7F >> n);
  for (int k = 1; k < n; ++k) {
    const auto cont = static_cast<unsigned char>(text[i + static_cast<std::size_t>(k)]);
    if ((cont & 0xC0) != 0x80) return std::nullopt;
    c = (c << 6) | (cont & 0x3F);
  }
  return c;
}

// The code points of UTF-8 text; a malformed byte is U+FFFD.
std::u32string code_points(std::string_view text) {
  std::u32string out;
  for (std::size_t i = 0; i < text.size();) {
    const int n = sequence_length(static_cast<unsigned char>(text[i]));
    const std::optional<char32_t> c =
        n == 0 || i + static_cast<std::size_t>(n) > text.size() ? std::nullopt : decode(text, i, n);
    out.push_back(c ? *c : U'\uFFFD');
    i += c ? static_cast<std::size_t>(n) : 1;
  }
  return out;
}

// A FreeType face of the label font, released with the object.
class Face {
 public:
  Face() {
    const std::filesystem::path font = find_label_font();
    if (FT_Init_FreeType(&lib_) != 0) throw std::runtime_error("render: cannot initialise FreeType");
    if (FT_New_Face(lib_, font.c_str(), 0, &face_) != 0) {
      FT_Done_FreeType(lib_);
      throw std::runtime_error("render: FreeType cannot open font " + font.string());
    }
  }
  ~Face() {
    FT_Done_Face(face_);
    FT_Done_FreeType(lib_);
  }
  Face(const Face&) = delete;
  Face& operator=(const Face&) = delete;
  FT_Face get() const { return face_; }

 private:
  FT_Library lib_ = nullptr;
  FT_Face face_ = nullptr;
};

}  // namespace

double text_width(std::string_view text, int em) {
  const Face face;
  double pen = 0;
  for (char32_t c : code_points(text)) pen += load(face.get(), c, em).advance;
  return pen;
}

void draw_text(Image& img, std::string_view text, double x, double baseline, int em, TextAlign align,
               std::array<std::uint8_t, 3> color) {
  const Face face;
  std::vector<std::pair<Glyph, double>> glyphs;
  double pen = 0;
  for (char32_t c : code_points(text)) {
    Glyph g = load(face.get(), c, em);
    const double advance = g.advance;
    glyphs.emplace_back(std::move(g), pen);
    pen += advance;
  }
  const double start = align == TextAlign::left ? x : align == TextAlign::center ? x - 0.5 * pen : x - pen;
  for (const auto& [g, at] : glyphs) {
    const int ox = static_cast<int>(std::lround(start + at)) + g.left;
    const int oy = static_cast<int>(std::lround(baseline)) - g.top;
    for (int y = 0; y < g.h; ++y)
      for (int xx = 0; xx < g.w; ++xx) {
        const int X = ox + xx, Y = oy + y;
        if (X < 0 || Y < 0 || X >= img.width || Y >= img.height) continue;
        const int a = g.cov[static_cast<std::size_t>(y) * static_cast<std::size_t>(g.w) + static_cast<std::size_t>(xx)];
        if (a == 0) continue;
        std::uint8_t* px = img.at(X, Y);
        for (int k = 0; k < 3; ++k) px[k] = static_cast<std::uint8_t>((px[k] * (255 - a) + color[k] * a + 127) / 255);
      }
  }
}

}  // namespace poltrack::render
