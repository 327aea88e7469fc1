#include "render/timeseries.hpp"

#include <plstream.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/plplot_png.hpp"

namespace poltrack::render {
namespace {

// cmap0 indices used below.
enum Color { kBackground = 0, kBlack = 1, kRed = 2, kGreen = 3, kBlue = 4, kGrey = 5, kLightGrey = 6 };

[[noreturn]] void fail(const std::filesystem::path& png, const std::string& what) {
  throw std::runtime_error(png.string() + ": " + what);
}

struct Panel {
  double ymin, ymax;
  const char* ylabel;
};

}  // namespace

void render_timeseries(const TraceFile& t, double eps, const std::filesystem::path& png, int width, int height) {
  if (width < 200 || height < 200 || width > 20000 || height > 20000)
    fail(png, "image size " + std::to_string(width) + "x" + std::to_string(height) + " out of range");
  if (!(eps > 0.0) || !std::isfinite(eps)) fail(png, "eps must be positive and finite");
  const std::size_t n = t.t_s.size();
  if (n == 0) fail(png, "the trace has no periods");
  if (t.chord.size() != n || t.s_out.size() != n || t.target.size() != n || (!t.phase.empty() && t.phase.size() != n))
    fail(png, "the trace columns have different lengths");

  // Data in PLplot's units: time in µs.
  std::vector<PLFLT> x(n), y(n), ytgt(n), chord(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = t.t_s[i] * 1e6;
    chord[i] = std::isfinite(t.chord[i]) ? t.chord[i] : 2.0;
  }
  double xmin = *std::min_element(x.begin(), x.end());
  double xmax = *std::max_element(x.begin(), x.end());
  if (!std::isfinite(xmin) || !std::isfinite(xmax)) fail(png, "non-finite time in the trace");
  if (xmax <= xmin) xmax = xmin + 1.0;

  // Markers by phase, at their chord values.
  std::vector<PLFLT> xr, yr, xg, yg;
  if (!t.phase.empty())
    for (std::size_t i = 0; i < n; ++i) {
      if (t.phase[i] == "rotation") {
        xr.push_back(x[i]);
        yr.push_back(chord[i]);
      } else if (t.phase[i] == "sgd") {
        xg.push_back(x[i]);
        yg.push_back(chord[i]);
      }
    }

  {
    PlplotPng out(png, width, height,
                  {{255, 255, 255},
                   {0, 0, 0},
                   {220, 30, 30},
                   {20, 160, 40},
                   {30, 80, 230},
                   {110, 110, 110},
                   {200, 200, 200},
                   {255, 255, 255}});
    plstream* pls = &out.pls();

    const Panel panels[5] = {{-1.15, 1.15, "s#d1#u"},
                             {-1.15, 1.15, "s#d2#u"},
                             {-1.15, 1.15, "s#d3#u"},
                             {0.0, 2.1, "chord |s#dout#u − t|"},
                             {0.0, 2.0 * eps, "chord (zoom)"}};
    const double left = 0.12, right = 0.97, top = 0.92, bottom = 0.08, gap = 0.022;
    const double ph = (top - bottom - 4 * gap) / 5.0;
    const double cheight = std::clamp(0.55 * std::min(width, height) / 900.0, 0.4, 0.8);
    pls->schr(0.0, cheight);

    for (int p = 0; p < 5; ++p) {
      const double vtop = top - p * (ph + gap);
      pls->vpor(left, right, vtop - ph, vtop);
      pls->wind(xmin, xmax, panels[p].ymin, panels[p].ymax);
      pls->col0(kLightGrey);
      pls->lsty(2);
      pls->width(0.5);
      pls->box("g", 0.0, 0, "g", 0.0, 0);  // light grid
      pls->lsty(1);
      pls->width(1.0);
      pls->col0(kBlack);
      pls->box(p == 4 ? "bcnst" : "bcst", 0.0, 0, "bcnstv", p < 3 ? 0.5 : 0.0, p < 3 ? 5 : 0);
      pls->mtex("l", 5.0, 0.5, 0.5, panels[p].ylabel);

      if (p < 3) {
        for (std::size_t i = 0; i < n; ++i) {
          y[i] = t.s_out[i][p];
          ytgt[i] = t.target[i][p];
        }
        pls->col0(kBlack);
        pls->width(1.6);
        pls->line(static_cast<PLINT>(n), x.data(), ytgt.data());
        pls->col0(kBlue);
        pls->width(1.0);
        pls->line(static_cast<PLINT>(n), x.data(), y.data());
      } else {
        pls->col0(kGrey);
        pls->width(1.0);
        pls->line(static_cast<PLINT>(n), x.data(), chord.data());
        // eps threshold, dashed.
        PLFLT ex[2] = {xmin, xmax}, ey[2] = {eps, eps};
        pls->col0(kBlack);
        pls->lsty(3);
        pls->line(2, ex, ey);
        pls->lsty(1);
        pls->ssym(0.0, 0.5);
        pls->col0(kRed);
        if (!xr.empty()) pls->poin(static_cast<PLINT>(xr.size()), xr.data(), yr.data(), 17);
        pls->col0(kGreen);
        if (!xg.empty()) pls->poin(static_cast<PLINT>(xg.size()), xg.data(), yg.data(), 17);
        pls->ssym(0.0, 1.0);
      }
    }

    pls->col0(kBlack);
    pls->vpor(left, right, bottom, top);
    pls->wind(0, 1, 0, 1);
    pls->mtex("b", 3.2, 0.5, 0.5, "t (µs)");
    char title[96];
    std::snprintf(title, sizeof title, "Tracking over time (ε = %g, dashed)", eps);
    pls->mtex("t", 2.6, 0.5, 0.5, title);
    // Legend above the plots: line colors, then the phase markers.
    pls->mtex("t", 0.8, 0.00, 0.0, "#[0x2014] target");
    pls->col0(kBlue);
    pls->mtex("t", 0.8, 0.16, 0.0, "#[0x2014] output");
    pls->col0(kRed);
    pls->mtex("t", 0.8, 1.00, 1.0, "• rotation");
    pls->col0(kGreen);
    pls->mtex("t", 0.8, 0.84, 1.0, "• SGD");
    out.commit();
  }
}

}  // namespace poltrack::render
