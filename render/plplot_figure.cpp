#include "render/plplot_figure.hpp"

#include "framework/core/error.hpp"
#include "framework/core/temp_file.hpp"
#include "framework/format/results_layout.hpp"

#include <plstream.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string_view>
#include <system_error>

namespace poltrack::render {
namespace fs = std::filesystem;

namespace {

std::mutex& plplot_mutex() {
  static std::mutex m;
  return m;
}

// Without the device, init() would prompt for one on stdin. plgDevs lists every
// device (the file devices of plgFileDevs leave out PLplot's own svg).
bool device_available(const char* name) {
  // The caller provides the arrays and their capacity in n.
  std::vector<const char*> menu_v(128, nullptr), devs_v(128, nullptr);
  const char** menu = menu_v.data();
  const char** devs = devs_v.data();
  int n = static_cast<int>(devs_v.size());
  plgDevs(&menu, &devs, &n);
  for (int i = 0; i < n; ++i)
    if (devs[i] != nullptr && std::string(devs[i]) == name) return true;
  return false;
}

// Tableau 10 without its grey, then darker and brighter hues that stay apart from them.
constexpr PlColor kPalette[kPaletteSize] = {{31, 119, 180},  {255, 127, 14}, {44, 160, 44},   {214, 39, 40},
                                            {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {188, 189, 34},
                                            {23, 190, 207},  {20, 20, 120},  {0, 95, 45},     {160, 0, 110},
                                            {230, 171, 2},   {0, 128, 128},  {100, 60, 10},   {120, 170, 255}};

}  // namespace

namespace {

// The PLplot device of each FigureFormat, in its order (layout::kFigureFormats').
// PLplot's svgcairo would draw text as glyph outlines: its own svg device keeps it text.
constexpr std::array<const char*, 3> kDevices{"pngcairo", "svg", "pdfcairo"};
static_assert(kDevices.size() == layout::kFigureFormats.size());

const char* device_of(FigureFormat f) { return kDevices[static_cast<std::size_t>(f)]; }

}  // namespace

std::vector<FigureFormat> figure_formats_of(const std::vector<std::string>& names) {
  const auto& known = layout::kFigureFormats;
  std::vector<FigureFormat> out;
  for (const std::string& n : names) {
    const auto it = std::find(known.begin(), known.end(), n);
    if (it == known.end()) {
      std::string valid;
      for (std::string_view k : known) valid += (valid.empty() ? "" : ", ") + std::string(k);
      throw Error(ErrorCategory::bad_input, "unknown figure format '" + n + "'; valid: " + valid);
    }
    out.push_back(static_cast<FigureFormat>(it - known.begin()));
  }
  if (out.empty()) throw Error(ErrorCategory::bad_input, "no figure format asked for");
  return out;
}

std::string_view extension_of(FigureFormat f) { return layout::kFigureFormats[static_cast<std::size_t>(f)]; }

PlColor palette_color(int i) { return kPalette[((i % kPaletteSize) + kPaletteSize) % kPaletteSize]; }

PlColor blend_on_white(PlColor c, double alpha) {
  auto mix = [&](int v) { return static_cast<int>(std::lround(255.0 - alpha * (255.0 - v))); };
  return {mix(c.r), mix(c.g), mix(c.b), 1.0};
}

std::string pl_text(const std::string& s) {
  std::string out;
  for (char ch : s) {
    out += ch;
    if (ch == '#') out += '#';
  }
  return out;
}

PlplotFigure::PlplotFigure(const fs::path& file, FigureFormat format, int width, int height,
                           const std::vector<PlColor>& cmap0)
    : lock_(plplot_mutex()), file_(file), format_(format), width_(width), height_(height) {
  if (width < 200 || height < 200 || width > 20000 || height > 20000)
    fail("image size " + std::to_string(width) + "x" + std::to_string(height) + " out of range");
  if (cmap0.empty()) fail("no colors");
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  tmp_ = temp_path_for(dir / file.filename());
  {
    // PLplot exits the process when it cannot open its output: make sure it can.
    std::ofstream probe(tmp_, std::ios::binary | std::ios::trunc);
    if (!probe) fail("cannot create " + tmp_.string());
  }
  try {
    pls_ = std::make_unique<plstream>();
    const char* device = device_of(format);
    if (!device_available(device))
      fail(std::string("PLplot device ") + device + " is not available (install plplot-driver-cairo)");
    // Device, file and size before init(), so PLplot never prompts on stdin.
    pls_->sdev(device);
    pls_->sfnam(tmp_.string().c_str());
    pls_->spage(0.0, 0.0, width, height, 0, 0);
    pls_->scmap0n(static_cast<PLINT>(cmap0.size()));
    for (std::size_t i = 0; i < cmap0.size(); ++i)
      pls_->scol0a(static_cast<PLINT>(i), cmap0[i].r, cmap0[i].g, cmap0[i].b, cmap0[i].a);
    pls_->init();
    pls_->adv(0);
    pls_->font(1);
    PLFLT x0, x1, y0, y1;
    pls_->gspa(x0, x1, y0, y1);
    page_w_mm_ = x1 - x0;
    page_h_mm_ = y1 - y0;
    PLFLT def = 0, ht = 0;
    pls_->gchr(def, ht);
    def_char_mm_ = def > 0 ? def : 1.0;
  } catch (...) {
    pls_.reset();
    std::error_code ec;
    fs::remove(tmp_, ec);
    throw;
  }
}

PlplotFigure::~PlplotFigure() {
  if (committed_) return;
  pls_.reset();
  if (!tmp_.empty()) {
    std::error_code ec;
    fs::remove(tmp_, ec);
  }
}

double PlplotFigure::text_px() const { return std::max(7.0, 11.2 * std::sqrt(std::min(width_, height_) / 650.0)); }

double PlplotFigure::line_scale() const { return std::clamp(std::min(width_, height_) / 650.0, 0.75, 20.0); }

void PlplotFigure::commit() {
  pls_.reset();  // ends the stream and closes the file
  std::error_code ec;
  const auto size = fs::file_size(tmp_, ec);
  if (ec || size == 0) fail("PLplot wrote no image");
  fs::rename(tmp_, file_, ec);
  if (ec) fail("cannot rename " + tmp_.string() + ": " + ec.message());
  committed_ = true;
}

namespace {
constexpr double kLegendLineFrac = 0.07;  // line sample length, fraction of the viewport width
constexpr double kLegendSpacing = 1.9;    // row height in character heights
constexpr double kLegendOffset = 0.02;    // from the viewport's edges
}  // namespace

LegendBox legend_box(PlplotFigure& out, const std::vector<LegendEntry>& entries, double text_scale, int columns) {
  LegendBox box;
  if (entries.empty()) return box;
  // pllegend's text scale is relative to the default character height.
  PLFLT def_mm = 0, cur_mm = 0;
  out->gchr(def_mm, cur_mm);
  PLFLT vx0, vx1, vy0, vy1;
  out->gvpd(vx0, vx1, vy0, vy1);
  const double vw_mm = (vx1 - vx0) * out.page_width_mm(), vh_mm = (vy1 - vy0) * out.page_height_mm();
  double text_mm = 0;
  for (const auto& e : entries) text_mm = std::max(text_mm, out.text_length_mm(pl_text(e.text)));
  text_mm *= text_scale * def_mm / cur_mm;
  const double row_mm = kLegendSpacing * def_mm * text_scale;
  const int n = static_cast<int>(entries.size());
  box.columns = std::clamp(columns, 1, n);
  const int rows = (n + box.columns - 1) / box.columns;
  box.height = ((rows + 0.4) * row_mm) / vh_mm;
  box.width = box.columns * (kLegendLineFrac + (text_mm + 2.5 * def_mm * text_scale) / vw_mm);
  return box;
}

namespace {

// The box's extent in viewport fractions.
void extent(const LegendBox& b, double& x0, double& x1, double& y0, double& y1) {
  const double w = b.width + kLegendOffset + 0.025, h = b.height + kLegendOffset + 0.025;  // + markers
  switch (b.pos) {
    case LegendPos::top_right:
    case LegendPos::bottom_right:
    case LegendPos::right:
      x0 = 1.0 - w, x1 = 1.0;
      break;
    case LegendPos::top_left:
    case LegendPos::bottom_left:
    case LegendPos::left:
      x0 = 0.0, x1 = w;
      break;
    default:
      x0 = 0.5 - w / 2, x1 = 0.5 + w / 2;
  }
  switch (b.pos) {
    case LegendPos::top_right:
    case LegendPos::top_left:
    case LegendPos::top:
      y0 = 1.0 - h, y1 = 1.0;
      break;
    case LegendPos::bottom_right:
    case LegendPos::bottom_left:
    case LegendPos::bottom:
      y0 = 0.0, y1 = h;
      break;
    default:
      y0 = 0.5 - h / 2, y1 = 0.5 + h / 2;
  }
}

}  // namespace

LegendBox place_legend(PlplotFigure& out, const std::vector<LegendEntry>& entries, double text_scale,
                       const std::vector<std::pair<double, double>>& points) {
  const LegendPos order[8] = {LegendPos::top_right,   LegendPos::top_left, LegendPos::bottom_right,
                              LegendPos::bottom_left, LegendPos::right,    LegendPos::left,
                              LegendPos::top,         LegendPos::bottom};
  LegendBox best;
  best.covered = -1;
  for (int columns = 1; columns <= 3; ++columns) {
    LegendBox b = legend_box(out, entries, text_scale, columns);
    if (columns > 1 && (b.width > 0.98 || b.columns < columns)) break;
    if (b.height > 0.98) continue;
    for (LegendPos pos : order) {
      b.pos = pos;
      double x0, x1, y0, y1;
      extent(b, x0, x1, y0, y1);
      b.covered = 0;
      for (const auto& [x, y] : points)
        if (x >= x0 && x <= x1 && y >= y0 && y <= y1) ++b.covered;
      if (best.covered < 0 || b.covered < best.covered) best = b;
    }
    if (best.covered == 0) break;
  }
  if (best.covered < 0) best = flattest_legend(out, entries, text_scale);
  return best;
}

LegendBox flattest_legend(PlplotFigure& out, const std::vector<LegendEntry>& entries, double text_scale) {
  LegendBox best = legend_box(out, entries, text_scale, 1);
  for (int columns = 2; columns <= 3; ++columns) {
    const LegendBox b = legend_box(out, entries, text_scale, columns);
    if (b.width > 0.98 || b.columns < columns) break;
    best = b;
  }
  best.pos = LegendPos::top_right;
  return best;
}

LegendBox make_room_for_legend(PlplotFigure& out, const std::vector<LegendEntry>& entries, double text_scale) {
  LegendBox box = legend_box(out, entries, text_scale, 1);
  PLFLT vx0, vx1, vy0, vy1;
  out->gvpd(vx0, vx1, vy0, vy1);
  const double width = box.width * (vx1 - vx0) + kLegendOffset + 0.01;  // of the page
  out->vpor(vx0, std::max(vx0 + 0.3, vx1 - width), vy0, vy1);
  box.pos = LegendPos::outside_right;
  return box;
}

void draw_legend(PlplotFigure& out, const std::vector<LegendEntry>& entries, const LegendBox& box, double text_scale,
                 int bg_color, int frame_color) {
  if (entries.empty()) return;
  const PLINT n = static_cast<PLINT>(entries.size());
  std::vector<PLINT> opts(n), text_colors(n, 1), box_colors(n), box_patterns(n, 0), line_colors(n), line_styles(n),
      symbol_colors(n), symbol_numbers(n, 1);
  std::vector<PLFLT> box_scales(n, 0.9), box_widths(n, 1.0), line_widths(n), symbol_scales(n, text_scale);
  std::vector<std::string> texts(n), symbols(n);
  std::vector<const char*> text_p(n), symbol_p(n);
  for (PLINT i = 0; i < n; ++i) {
    const LegendEntry& e = entries[static_cast<std::size_t>(i)];
    opts[i] = PL_LEGEND_LINE | (e.box_color >= 0 ? PL_LEGEND_COLOR_BOX : 0) | (e.symbol.empty() ? 0 : PL_LEGEND_SYMBOL);
    box_colors[i] = e.box_color >= 0 ? e.box_color : 0;
    line_colors[i] = e.line_color;
    line_styles[i] = e.line_style;
    line_widths[i] = e.line_width;
    symbol_colors[i] = e.symbol_color >= 0 ? e.symbol_color : e.line_color;
    texts[static_cast<std::size_t>(i)] = pl_text(e.text);
    symbols[static_cast<std::size_t>(i)] = e.symbol.empty() ? " " : e.symbol;
  }
  for (PLINT i = 0; i < n; ++i) {
    text_p[i] = texts[static_cast<std::size_t>(i)].c_str();
    symbol_p[i] = symbols[static_cast<std::size_t>(i)].c_str();
  }
  PLINT position = PL_POSITION_INSIDE | PL_POSITION_VIEWPORT;
  switch (box.pos) {
    case LegendPos::top_right:
      position |= PL_POSITION_TOP | PL_POSITION_RIGHT;
      break;
    case LegendPos::top_left:
      position |= PL_POSITION_TOP | PL_POSITION_LEFT;
      break;
    case LegendPos::bottom_right:
      position |= PL_POSITION_BOTTOM | PL_POSITION_RIGHT;
      break;
    case LegendPos::bottom_left:
      position |= PL_POSITION_BOTTOM | PL_POSITION_LEFT;
      break;
    case LegendPos::right:
      position |= PL_POSITION_RIGHT;
      break;
    case LegendPos::left:
      position |= PL_POSITION_LEFT;
      break;
    case LegendPos::top:
      position |= PL_POSITION_TOP;
      break;
    case LegendPos::bottom:
      position |= PL_POSITION_BOTTOM;
      break;
    case LegendPos::outside_right:  // from the page's top left: beside the viewport, level with its top
      position = PL_POSITION_INSIDE | PL_POSITION_SUBPAGE | PL_POSITION_LEFT | PL_POSITION_TOP;
      break;
  }
  const PLINT rows = (n + box.columns - 1) / box.columns;
  PLFLT w = 0, h = 0;
  const bool middle_x = box.pos == LegendPos::top || box.pos == LegendPos::bottom;
  const bool middle_y = box.pos == LegendPos::left || box.pos == LegendPos::right;
  double x = middle_x ? 0.0 : kLegendOffset, y = middle_y ? 0.0 : kLegendOffset;
  if (box.pos == LegendPos::outside_right) {
    PLFLT vx0, vx1, vy0, vy1;
    out->gvpd(vx0, vx1, vy0, vy1);
    x = vx1 + kLegendOffset;
    y = 1.0 - vy1;
  }
  out->legend(&w, &h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, position, x, y, kLegendLineFrac, bg_color,
              frame_color, 1, rows, box.columns, n, opts.data(), 1.0, text_scale, kLegendSpacing, 0.0,
              text_colors.data(), text_p.data(), box_colors.data(), box_patterns.data(), box_scales.data(),
              box_widths.data(), line_colors.data(), line_styles.data(), line_widths.data(), symbol_colors.data(),
              symbol_scales.data(), symbol_numbers.data(), symbol_p.data());
}

namespace {

// The subtitle's parts joined by "; " on one line when it fits `width_mm`, else on two
// (the split that makes the longer line shortest); `length` measures a line.
template <class Length>
std::vector<std::string> join_parts(const std::vector<std::string>& parts, double width_mm, Length length) {
  auto join = [&](std::size_t from, std::size_t to) {
    std::string s;
    for (std::size_t i = from; i < to; ++i) s += (i == from ? "" : "; ") + parts[i];
    return pl_text(s);
  };
  if (parts.empty()) return {};
  const std::string one = join(0, parts.size());
  if (length(one) <= width_mm || parts.size() == 1) return {one};
  std::size_t best = 1;
  double best_len = 1e300;
  for (std::size_t k = 1; k < parts.size(); ++k) {
    const double l = std::max(length(join(0, k)), length(join(k, parts.size())));
    if (l < best_len) best = k, best_len = l;
  }
  return {join(0, best), join(best, parts.size())};
}

// A line still too wide, wrapped once at the space that balances its halves.
template <class Length>
void wrap_line(const std::string& line, double width_mm, Length length, std::vector<std::string>& out) {
  std::size_t best = std::string::npos;
  double best_len = 1e300;
  if (length(line) > width_mm)
    for (std::size_t at = line.find(' '); at != std::string::npos; at = line.find(' ', at + 1)) {
      const double l = std::max(length(line.substr(0, at)), length(line.substr(at + 1)));
      if (l < best_len) best = at, best_len = l;
    }
  if (best == std::string::npos) {
    out.push_back(line);
    return;
  }
  out.push_back(line.substr(0, best));
  out.push_back(line.substr(best + 1));
}

}  // namespace

void draw_titles(PlplotFigure& out, double scale, const std::string& title, const std::vector<std::string>& parts) {
  PLFLT def_mm = 0, cur_mm = 0;
  out->gchr(def_mm, cur_mm);
  PLFLT vx0, vx1, vy0, vy1;
  out->gvpd(vx0, vx1, vy0, vy1);
  // Centred on the viewport, within the page.
  const double centre = 0.5 * (vx0 + vx1);
  const double width_mm =
      std::min((vx1 - vx0) * 1.06, 2.0 * std::min(centre, 1.0 - centre) * 0.97) * out.page_width_mm();
  const double base_mm = def_mm * scale;
  // Length at the subtitle's scale (0.85).
  auto length = [&](const std::string& text) {
    PLFLT d = 0, ht = 0;
    out->gchr(d, ht);
    return out.text_length_mm(text) / ht * base_mm * 0.85;
  };
  std::vector<std::string> lines;
  for (const std::string& line : join_parts(parts, width_mm, length)) wrap_line(line, width_mm, length, lines);
  // mtex places the middle of the text `disp` character heights from the edge.
  double centre_mm = 1.0 * base_mm;
  for (std::size_t i = lines.size(); i-- > 0;) {
    double s = 0.85 * scale;
    const double l = length(lines[i]);
    if (l > width_mm) s *= width_mm / l;
    out->schr(0.0, s);
    out->mtex("t", centre_mm / (def_mm * s), 0.5, 0.5, lines[i].c_str());
    centre_mm += 1.3 * base_mm;
  }
  centre_mm += 0.5 * base_mm;
  out->schr(0.0, scale * 1.15);
  out->mtex("t", centre_mm / (def_mm * scale * 1.15), 0.5, 0.5, pl_text(title).c_str());
  out->schr(0.0, scale);
}

bool label_short_log_axis(PlplotFigure& out, char axis, double w0, double w1) {
  const double span = w1 - w0;
  if (!(span > 0) || span >= 2.5) return false;
  std::vector<int> mantissas = span < 0.7 ? std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8, 9} : std::vector<int>{1, 2, 5};
  // Labels that would touch their neighbours: PLplot's decades instead.
  PLFLT vx0, vx1, vy0, vy1, def = 0, ht = 0;
  out->gvpd(vx0, vx1, vy0, vy1);
  out->gchr(def, ht);
  const double length_mm = axis == 'x' ? (vx1 - vx0) * out.page_width_mm() : (vy1 - vy0) * out.page_height_mm();
  const double closest = std::log10(span < 0.7 ? 10.0 / 9.0 : 2.0) / span * length_mm;  // mm between two labels
  char widest[32];
  std::snprintf(widest, sizeof widest, "%g", std::pow(10.0, std::ceil(w1)));
  const double needed = axis == 'x' ? 1.3 * out.text_length_mm(widest) : 1.6 * ht;
  if (closest < needed) return false;
  for (int k = static_cast<int>(std::floor(w0)) - 1; k <= static_cast<int>(std::ceil(w1)); ++k)
    for (int m : mantissas) {
      const double v = m * std::pow(10.0, k);
      const double lv = std::log10(v);
      if (lv < w0 - 1e-9 || lv > w1 + 1e-9) continue;
      char text[32];
      std::snprintf(text, sizeof text, "%g", v);
      const double f = (lv - w0) / span;
      if (axis == 'x')
        out->mtex("b", 1.6, f, 0.5, text);
      else
        out->mtex("lv", 0.7, f, 1.0, text);
    }
  return true;
}

double PlplotFigure::text_length_mm(const std::string& text) {
  // PLplot's own plstrl is not exported. The cairo driver draws with the sans font
  // (DejaVu Sans) at an em of about 1.35 character heights: sum its advance widths
  // (font units of 2048 per em) for printable ASCII, a digit's width otherwise.
  static constexpr short kAdvance[95] = {
      651,  821,  942,  1716, 1303, 1946, 1597, 563,  799,  799,  1024, 1716, 651,  739,  651,  690,  1303, 1303, 1303,
      1303, 1303, 1303, 1303, 1303, 1303, 1303, 690,  690,  1716, 1716, 1716, 1087, 2048, 1401, 1405, 1430, 1577, 1294,
      1178, 1587, 1540, 604,  604,  1343, 1141, 1767, 1532, 1612, 1235, 1612, 1423, 1300, 1251, 1499, 1401, 2025, 1403,
      1251, 1403, 799,  690,  799,  1716, 1024, 1024, 1255, 1300, 1126, 1300, 1260, 721,  1300, 1298, 569,  569,  1186,
      569,  1995, 1298, 1253, 1300, 1300, 842,  1067, 803,  1298, 1212, 1675, 1212, 1212, 1075, 1303, 690,  1303, 1716};
  PLFLT def = 0, ht = 0;
  pls_->gchr(def, ht);
  double units = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if ((c & 0xC0) == 0x80) continue;  // UTF-8 continuation byte
    if (c == '#' && i + 1 < text.size() && text[i + 1] == '#') ++i;
    units += (c >= 32 && c < 127) ? kAdvance[c - 32] : 1303;
  }
  return units / 2048.0 * 1.35 * ht;
}

void PlplotFigure::fail(const std::string& what) const { throw std::runtime_error(file_.string() + ": " + what); }

}  // namespace poltrack::render
