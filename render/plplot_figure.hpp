// The PLplot boilerplate of every 2D figure: one file in one format — PNG (pngcairo),
// SVG (PLplot's own svg device, which writes text as <text>) or PDF (pdfcairo, its
// fonts embedded) — with no X server and never a prompt on stdin, written atomically
// (a temporary name in the same folder, renamed into place by commit()). Every format
// has the same page: the image's pixels are the vector formats' points.
//
// Thread-safety: PLplot keeps global state (the current stream); a PlplotFigure holds a
// process-wide lock from construction to commit() or destruction, so figures drawn from
// several threads are serialized (do not make a second one in the same thread while the
// first is alive).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "render/figure_format.hpp"

class plstream;

namespace poltrack::render {

// One cmap0 entry; alpha < 1 for translucent fills.
struct PlColor {
  int r = 0, g = 0, b = 0;
  double a = 1.0;
};

// Colors distinct from each other and from black (the reference) and grey (grids), for
// lines of up to this many strategies (then they repeat, with other line styles).
inline constexpr int kPaletteSize = 16;
PlColor palette_color(int i);

// The color a translucent fill of `c` with opacity `alpha` shows over white.
PlColor blend_on_white(PlColor c, double alpha);

class PlplotFigure {
 public:
  // Checks the size (200 .. 20000 px), creates the temporary file, starts a stream of
  // the format's device of width × height px (pt) with `cmap0` as color map 0 (entry 0
  // the background) and advances to the page. Throws std::runtime_error "<file>: what"
  // (size out of range, folder not writable, device unavailable).
  PlplotFigure(const std::filesystem::path& file, FigureFormat format, int width, int height,
               const std::vector<PlColor>& cmap0);
  ~PlplotFigure();  // without commit(): ends the stream and removes the temporary file
  PlplotFigure(const PlplotFigure&) = delete;
  PlplotFigure& operator=(const PlplotFigure&) = delete;

  plstream& pls() { return *pls_; }
  plstream* operator->() { return pls_.get(); }
  int width() const { return width_; }
  int height() const { return height_; }

  FigureFormat format() const { return format_; }

  // The plschr scale that makes characters `px` pixels high (the default height grows
  // with the image).
  double char_scale(double px) const { return px / (def_char_mm_ * width_ / page_w_mm_); }
  // Text height (px) and line width factor that read well at this image size.
  double text_px() const;
  double line_scale() const;

  // The page (one subpage) in mm, PLplot's unit for text sizes and string lengths.
  double page_width_mm() const { return page_w_mm_; }
  double page_height_mm() const { return page_h_mm_; }

  // Length in mm of `text` (PLplot text, escapes allowed) at the current character height.
  double text_length_mm(const std::string& text);

  // Ends the stream, checks that PLplot wrote an image and renames it into place.
  void commit();
  [[noreturn]] void fail(const std::string& what) const;

 private:
  std::unique_lock<std::mutex> lock_;
  std::filesystem::path file_, tmp_;
  FigureFormat format_ = FigureFormat::png;
  int width_ = 0, height_ = 0;
  double page_w_mm_ = 0, page_h_mm_ = 0, def_char_mm_ = 1;
  std::unique_ptr<plstream> pls_;
  bool committed_ = false;
};

// One figure in each of `formats`: `draw(PlplotFigure&)` on a fresh stream per format,
// written to `stem`.<extension>; the files written, in the order of `formats`.
template <class Draw>
std::vector<std::filesystem::path> draw_figure(const std::filesystem::path& stem,
                                               const std::vector<FigureFormat>& formats, int width, int height,
                                               const std::vector<PlColor>& cmap0, Draw&& draw) {
  std::vector<std::filesystem::path> files;
  for (const FigureFormat f : formats) {
    std::filesystem::path file = stem;
    file += "." + std::string(extension_of(f));
    PlplotFigure out(file, f, width, height, cmap0);
    draw(out);
    out.commit();
    files.push_back(file);
  }
  return files;
}

// A legend inside the plot's viewport (PLplot's pllegend): one row per entry, a line
// sample (with an optional translucent box behind it and an optional symbol on it)
// and the text.
struct LegendEntry {
  std::string text;
  int line_color = 1, line_style = 1;  // cmap0 index, PLplot line style (1 solid)
  double line_width = 2.0;
  int box_color = -1;     // cmap0 index of a translucent box behind the line; -1 none
  std::string symbol;     // drawn with plstring on the line sample; empty none
  int symbol_color = -1;  // -1: the line color
};

// Where the legend sits inside the viewport: a corner or the middle of a side.
// outside_right: beside the viewport, which make_room_for_legend narrowed for it.
enum class LegendPos { top_right, top_left, bottom_right, bottom_left, right, left, top, bottom, outside_right };

// More entries than this and a legend goes beside the plot, where it hides nothing.
inline constexpr std::size_t kLegendInsideMax = 6;

struct LegendBox {
  double width = 0, height = 0;  // fractions of the viewport
  int columns = 1;
  LegendPos pos = LegendPos::top_right;
  int covered = 0;  // data points under it
};

// The legend's size for the current viewport with text `text_scale` times PLplot's
// default character height (estimated from the text lengths) in that many columns.
LegendBox legend_box(PlplotFigure& out, const std::vector<LegendEntry>& entries, double text_scale, int columns);
// The placement (1 to 3 columns, any LegendPos) that covers the fewest of `points`
// (viewport fractions (x, y), 0..1 inside): fewer columns first, then corners before
// sides, top right first.
LegendBox place_legend(PlplotFigure& out, const std::vector<LegendEntry>& entries, double text_scale,
                       const std::vector<std::pair<double, double>>& points);
// The placement at the top right with the least height (for growing the y range to
// make room when every placement covers data).
LegendBox flattest_legend(PlplotFigure& out, const std::vector<LegendEntry>& entries, double text_scale);
// Narrows the current viewport from the right to hold the legend beside it (one
// column, top aligned) and returns the legend's box there.
LegendBox make_room_for_legend(PlplotFigure& out, const std::vector<LegendEntry>& entries, double text_scale);
// Draws the legend at its place in the current viewport on a background of cmap0
// `bg_color` framed in `frame_color`.
void draw_legend(PlplotFigure& out, const std::vector<LegendEntry>& entries, const LegendBox& box, double text_scale,
                 int bg_color, int frame_color);

// A title above the current viewport (`scale` times the default character height,
// enlarged) and below it the subtitle `parts` joined by "; " — on one line when it fits
// the viewport's width, else on two, shrunk if still too long.
void draw_titles(PlplotFigure& out, double scale, const std::string& title, const std::vector<std::string>& parts);

// PLplot labels a log axis only at decades. For a log axis of the current window
// spanning [w0, w1] (log10 units) of under 2.5 decades, this writes labels at 1, 2, 5
// (under 0.7 decades: every mantissa) × 10^k on the bottom ('x') or left ('y') edge and
// returns true; otherwise nothing, false (label it with plbox's "n").
bool label_short_log_axis(PlplotFigure& out, char axis, double w0, double w1);

// Text for PLplot: '#' starts an escape sequence there, so a literal one is doubled.
std::string pl_text(const std::string& s);

}  // namespace poltrack::render
