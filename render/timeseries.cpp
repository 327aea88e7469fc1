#include "render/timeseries.hpp"

#include <fmt/format.h>
#include <plstream.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/labels.hpp"
#include "render/plplot_figure.hpp"

namespace poltrack::render {
namespace {

// cmap0 indices used below.
enum Color { kBackground = 0, kBlack = 1, kRed = 2, kGreen = 3, kBlue = 4, kGrey = 5, kLightGrey = 6 };

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& what) {
  throw std::runtime_error(file.string() + ": " + what);
}

struct Panel {
  double ymin, ymax;
  std::string ylabel;
};

// The trace in PLplot's units (time in µs), the phase markers at their chords.
struct Series {
  std::vector<PLFLT> x, chord, xr, yr, xg, yg;
  double xmin = 0, xmax = 1, zoom = 0;  // zoom: top of the zoomed chord panel
};

void check(const TraceFile& t, const TimeseriesOptions& opt, const std::filesystem::path& stem) {
  if (opt.width < 200 || opt.height < 200 || opt.width > 20000 || opt.height > 20000)
    fail(stem, "image size " + std::to_string(opt.width) + "x" + std::to_string(opt.height) + " out of range");
  if (opt.eps && (!(*opt.eps > 0.0) || !std::isfinite(*opt.eps))) fail(stem, "eps must be positive and finite");
  const std::size_t n = t.t_s.size();
  if (n == 0) fail(stem, "the trace has no periods");
  if (t.chord.size() != n || t.s_out.size() != n || t.target.size() != n || (!t.phase.empty() && t.phase.size() != n))
    fail(stem, "the trace columns have different lengths");
}

Series series_of(const TraceFile& t, const TimeseriesOptions& opt, const std::filesystem::path& stem) {
  Series s;
  const std::size_t n = t.t_s.size();
  s.x.resize(n);
  s.chord.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.x[i] = t.t_s[i] * 1e6;
    s.chord[i] = std::isfinite(t.chord[i]) ? t.chord[i] : 2.0;
  }
  s.xmin = *std::min_element(s.x.begin(), s.x.end());
  s.xmax = *std::max_element(s.x.begin(), s.x.end());
  if (!std::isfinite(s.xmin) || !std::isfinite(s.xmax)) fail(stem, "non-finite time in the trace");
  if (s.xmax <= s.xmin) s.xmax = s.xmin + 1.0;
  for (std::size_t i = 0; i < n && !t.phase.empty(); ++i) {
    if (t.phase[i] == "rotation") {
      s.xr.push_back(s.x[i]);
      s.yr.push_back(s.chord[i]);
    } else if (t.phase[i] == "sgd") {
      s.xg.push_back(s.x[i]);
      s.yg.push_back(s.chord[i]);
    }
  }
  if (opt.eps) {
    s.zoom = 2.0 * *opt.eps;
  } else {  // no threshold: the zoom shows the bulk of the error
    std::vector<PLFLT> c = s.chord;
    const std::size_t k = std::min(n - 1, static_cast<std::size_t>(0.99 * static_cast<double>(n)));
    std::nth_element(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(k), c.end());
    s.zoom = std::clamp(2.0 * c[k], 1e-3, 2.1);
  }
  return s;
}

// The s1, s2, s3 panels: output and target.
void draw_component(plstream& pls, const TraceFile& t, const Series& s, int p) {
  const std::size_t n = s.x.size();
  std::vector<PLFLT> y(n), ytgt(n);
  for (std::size_t i = 0; i < n; ++i) {
    y[i] = t.s_out[i][p];
    ytgt[i] = t.target[i][p];
  }
  pls.col0(kBlack);
  pls.width(1.6);
  pls.line(static_cast<PLINT>(n), s.x.data(), ytgt.data());
  pls.col0(kBlue);
  pls.width(1.0);
  pls.line(static_cast<PLINT>(n), s.x.data(), y.data());
}

// The chord panels: the error, the threshold, the phase markers.
void draw_chord(plstream& pls, const TimeseriesOptions& opt, const Series& s) {
  pls.col0(kGrey);
  pls.width(1.0);
  pls.line(static_cast<PLINT>(s.x.size()), s.x.data(), s.chord.data());
  if (opt.eps) {
    PLFLT ex[2] = {s.xmin, s.xmax}, ey[2] = {*opt.eps, *opt.eps};
    pls.col0(kBlack);
    pls.lsty(3);
    pls.line(2, ex, ey);
    pls.lsty(1);
  }
  pls.ssym(0.0, 0.5);
  pls.col0(kRed);
  if (!s.xr.empty()) pls.poin(static_cast<PLINT>(s.xr.size()), s.xr.data(), s.yr.data(), 17);
  pls.col0(kGreen);
  if (!s.xg.empty()) pls.poin(static_cast<PLINT>(s.xg.size()), s.xg.data(), s.yg.data(), 17);
  pls.ssym(0.0, 1.0);
}

// The time axis, the titles and the legend above the panels: line colors, then the
// phases the trace has.
void draw_header(plstream& pls, const TimeseriesOptions& opt, const Series& s, double left, double right, double bottom,
                 double top) {
  pls.col0(kBlack);
  pls.vpor(left, right, bottom, top);
  pls.wind(0, 1, 0, 1);
  pls.mtex("b", 3.2, 0.5, 0.5, "t (µs)");
  std::string title = opt.title;
  if (opt.eps) title += fmt::format(" (switching threshold ε = {}, dashed)", rounded(*opt.eps));
  pls.mtex("t", 4.0, 0.5, 0.5, pl_text(title).c_str());
  std::string sub;
  for (const auto& part : opt.subtitle) sub += (sub.empty() ? "" : "; ") + part;
  if (!sub.empty()) pls.mtex("t", 2.5, 0.5, 0.5, pl_text(sub).c_str());
  pls.mtex("t", 0.8, 0.00, 0.0, "#[0x2014] target");
  pls.col0(kBlue);
  pls.mtex("t", 0.8, 0.16, 0.0, "#[0x2014] output");
  double at = 1.0;
  if (!s.xr.empty()) {
    pls.col0(kRed);
    pls.mtex("t", 0.8, at, 1.0, "• rotation");
    at -= 0.16;
  }
  if (!s.xg.empty()) {
    pls.col0(kGreen);
    pls.mtex("t", 0.8, at, 1.0, "• SGD");
  }
}

void draw(PlplotFigure& out, const TraceFile& t, const TimeseriesOptions& opt, const Series& s) {
  plstream& pls = out.pls();
  const Panel panels[5] = {{-1.15, 1.15, "s#d1#u"},
                           {-1.15, 1.15, "s#d2#u"},
                           {-1.15, 1.15, "s#d3#u"},
                           {0.0, 2.1, "chord |s#dout#u − t|"},
                           {0.0, s.zoom, "chord (zoom)"}};
  const double left = 0.12, right = 0.97, top = 0.91, bottom = 0.08, gap = 0.022;
  const double ph = (top - bottom - 4 * gap) / 5.0;
  pls.schr(0.0, std::clamp(0.55 * std::min(opt.width, opt.height) / 900.0, 0.4, 0.8));
  for (int p = 0; p < 5; ++p) {
    const double vtop = top - p * (ph + gap);
    pls.vpor(left, right, vtop - ph, vtop);
    pls.wind(s.xmin, s.xmax, panels[p].ymin, panels[p].ymax);
    pls.col0(kLightGrey);
    pls.lsty(2);
    pls.width(0.5);
    pls.box("g", 0.0, 0, "g", 0.0, 0);  // light grid
    pls.lsty(1);
    pls.width(1.0);
    pls.col0(kBlack);
    pls.box(p == 4 ? "bcnst" : "bcst", 0.0, 0, "bcnstv", p < 3 ? 0.5 : 0.0, p < 3 ? 5 : 0);
    pls.mtex("l", 5.0, 0.5, 0.5, panels[p].ylabel.c_str());
    if (p < 3)
      draw_component(pls, t, s, p);
    else
      draw_chord(pls, opt, s);
  }
  draw_header(pls, opt, s, left, right, bottom, top);
}

}  // namespace

std::vector<std::filesystem::path> render_timeseries(const TraceFile& t, const TimeseriesOptions& opt,
                                                     const std::filesystem::path& stem) {
  check(t, opt, stem);
  const Series s = series_of(t, opt, stem);
  const std::vector<PlColor> cmap{{255, 255, 255}, {0, 0, 0},       {220, 30, 30},   {20, 160, 40},
                                  {30, 80, 230},   {110, 110, 110}, {200, 200, 200}, {255, 255, 255}};
  return draw_figure(stem, opt.formats, opt.width, opt.height, cmap, [&](PlplotFigure& out) { draw(out, t, opt, s); });
}

}  // namespace poltrack::render
