#include "render/timeline.hpp"

#include <fmt/format.h>
#include <plstream.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "framework/core/fnv1a.hpp"
#include "framework/format/file_names.hpp"
#include "render/bootstrap.hpp"
#include "render/labels.hpp"
#include "render/plplot_figure.hpp"
#include "render/strategy_style.hpp"
#include "render/trace_file.hpp"

namespace poltrack::render {
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Line i in cmap0 entry kFirst + 2i, its band in kFirst + 2i + 1.
enum : int { kWhite = 0, kBlack = 1, kGrey = 2, kGridGrey = 3, kLegendBg = 4, kFirst = 5 };

// One strategy's traced trials at a point: per trial, each bin's mean chord.
struct Strategy {
  std::string label;  // as the manifest has it
  bool oracle = false;
  std::vector<std::vector<double>> bins;  // [trial][bin]
  std::vector<double> mean, lo, hi;       // per bin
};

struct Point {
  std::string folder;
  std::int64_t index = 0;
  double t_end_us = 0;
  std::vector<Strategy> strategies;
};

// The bins of one trace: bin k holds periods [k n / B, (k + 1) n / B).
std::vector<double> binned(const TraceFile& t, int bins, double& t_end_us) {
  const std::size_t n = t.chord.size(), b = std::min<std::size_t>(static_cast<std::size_t>(bins), n);
  std::vector<double> out(b, kNaN);
  for (std::size_t k = 0; k < b; ++k) {
    double sum = 0;
    std::size_t count = 0;
    for (std::size_t i = k * n / b; i < (k + 1) * n / b; ++i)
      if (std::isfinite(t.chord[i])) {
        sum += t.chord[i];
        ++count;
      }
    if (count) out[k] = sum / static_cast<double>(count);
  }
  if (!t.t_s.empty()) t_end_us = std::max(t_end_us, t.t_s.back() * 1e6);
  return out;
}

void summarize(Strategy& s) {
  std::size_t bins = 0;
  for (const auto& b : s.bins) bins = std::max(bins, b.size());
  for (std::size_t k = 0; k < bins; ++k) {
    std::vector<double> v;
    for (const auto& b : s.bins)
      if (k < b.size() && std::isfinite(b[k])) v.push_back(b[k]);
    double sum = 0;
    for (double x : v) sum += x;
    s.mean.push_back(v.empty() ? kNaN : sum / static_cast<double>(v.size()));
    const MeanInterval iv = bootstrap_mean_interval(v, fnv1a(s.label) + k);
    s.lo.push_back(iv.lo);
    s.hi.push_back(iv.hi);
  }
}

std::vector<Point> collect(const fs::path& dir, const Manifest& manifest,
                           const std::vector<std::pair<std::string, TracePath>>& traces, int bins) {
  std::map<std::int64_t, Point> by_point;
  for (const auto& [rel, name] : traces) {
    Point& p = by_point[name.point()];
    p.folder = name.point_folder;
    p.index = name.point();
    const ManifestStrategy* m = manifest.strategy(name.point(), name.label);
    if (!m)
      for (const ManifestStrategy& s : manifest.strategies)
        if (s.point == name.point() && file_safe(s.label) == name.label) m = &s;
    const std::string label = m ? m->label : name.label;
    auto it =
        std::find_if(p.strategies.begin(), p.strategies.end(), [&](const Strategy& s) { return s.label == label; });
    if (it == p.strategies.end()) {
      p.strategies.push_back({label, m && m->oracle, {}, {}, {}, {}});
      it = p.strategies.end() - 1;
    }
    it->bins.push_back(binned(read_trace(dir / rel), bins, p.t_end_us));
  }
  std::vector<Point> out;
  for (auto& [index, p] : by_point) {
    const bool several =
        std::any_of(p.strategies.begin(), p.strategies.end(), [](const Strategy& s) { return s.bins.size() >= 2; });
    if (!several) continue;
    for (Strategy& s : p.strategies) summarize(s);
    out.push_back(std::move(p));
  }
  return out;
}

double x_of(const Point& p, const Strategy& s, std::size_t k) {
  return (static_cast<double>(k) + 0.5) / static_cast<double>(s.mean.size()) * p.t_end_us;
}

// The legend entries, one per strategy, and the highest mean or band top.
std::vector<LegendEntry> legend_of(const Point& p, double lw, double& top) {
  std::vector<LegendEntry> entries;
  top = 0;
  for (std::size_t i = 0; i < p.strategies.size(); ++i) {
    const Strategy& s = p.strategies[i];
    const StrategyStyle st = strategy_style(s.label, s.oracle);
    const bool banded = std::any_of(s.lo.begin(), s.lo.end(), [](double v) { return std::isfinite(v); });
    const int color = kFirst + 2 * static_cast<int>(i);
    entries.push_back({fmt::format("{} ({} trials)", strategy_legend(s.label, s.oracle), s.bins.size()), color,
                       st.line_style, 2.0 * lw * st.width, banded ? color + 1 : -1, "", -1});
    for (std::size_t k = 0; k < s.mean.size(); ++k)
      top = std::max({top, std::isfinite(s.mean[k]) ? s.mean[k] : 0.0, std::isfinite(s.hi[k]) ? s.hi[k] : 0.0});
  }
  return entries;
}

// Strategy i's band, bin by bin, then its line of means.
void draw_strategy(plstream& pls, const Point& p, std::size_t i, const LegendEntry& e) {
  const Strategy& s = p.strategies[i];
  pls.col0(kFirst + 2 * static_cast<int>(i) + 1);
  const double half = 0.5 * p.t_end_us / static_cast<double>(s.mean.size());
  for (std::size_t k = 0; k < s.mean.size(); ++k) {
    if (!std::isfinite(s.lo[k])) continue;
    const double xm = x_of(p, s, k);
    PLFLT x[4] = {xm - half, xm + half, xm + half, xm - half}, y[4] = {s.lo[k], s.lo[k], s.hi[k], s.hi[k]};
    pls.fill(4, x, y);
  }
  std::vector<PLFLT> x, y;
  for (std::size_t k = 0; k < s.mean.size(); ++k)
    if (std::isfinite(s.mean[k])) {
      x.push_back(x_of(p, s, k));
      y.push_back(s.mean[k]);
    }
  pls.col0(e.line_color);
  pls.lsty(e.line_style);
  pls.width(e.line_width);
  if (x.size() >= 2) pls.line(static_cast<PLINT>(x.size()), x.data(), y.data());
  pls.lsty(1);
}

void draw_labels(PlplotFigure& out, const Point& p, const Manifest& manifest, double scale) {
  plstream& pls = out.pls();
  pls.col0(kBlack);
  pls.mtex("b", 3.4, 0.5, 0.5, "t (µs)");
  pls.mtex("l", 5.2, 0.5, 0.5, "chord |s#dout#u − target|, mean over trials");
  const std::optional<ManifestPoint> mp = manifest.point(p.index);
  std::string where = fmt::format("point {}", p.index);
  if (mp && !mp->variant.empty() && mp->variant != "default") where += ", variant " + mp->variant;
  if (mp && !mp->axes.empty()) where += ": " + sweep_text(mp->axes, manifest.axis_units);
  draw_titles(out, scale,
              fmt::format("{}chord error over time", manifest.experiment.empty() ? "" : manifest.experiment + ": "),
              {where, fmt::format("line: mean over the traced trials of each bin's mean chord; band: 95% BCa bootstrap "
                                  "CI over the trials (none under {})",
                                  kMinValuesForInterval)});
}

void draw(PlplotFigure& out, const Point& p, const Manifest& manifest) {
  plstream& pls = out.pls();
  const double scale = out.char_scale(out.text_px()), lw = out.line_scale();
  pls.schr(0.0, scale);
  pls.vpor(0.11, 0.97, 0.11, 0.87);
  double top = 0;
  const std::vector<LegendEntry> entries = legend_of(p, lw, top);
  const LegendBox box = entries.size() > kLegendInsideMax ? make_room_for_legend(out, entries, 0.9 * scale)
                                                          : flattest_legend(out, entries, 0.9 * scale);
  const double y1 = std::max(top, 1e-3) * (1.08 + (box.pos == LegendPos::outside_right ? 0.0 : box.height + 0.05));
  pls.wind(0.0, std::max(p.t_end_us, 1e-9), 0.0, y1);
  pls.col0(kGridGrey);
  pls.width(0.6 * lw);
  pls.box("g", 0.0, 0, "g", 0.0, 0);
  for (std::size_t i = 0; i < p.strategies.size(); ++i) draw_strategy(pls, p, i, entries[i]);
  pls.col0(kBlack);
  pls.width(1.0 * lw);
  pls.box("bcnst", 0.0, 0, "bcnstv", 0.0, 0);
  draw_legend(out, entries, box, 0.9 * scale, kLegendBg, kGrey);
  draw_labels(out, p, manifest, scale);
}

}  // namespace

std::vector<fs::path> render_timelines(const fs::path& results_dir, const Manifest& manifest,
                                       const std::vector<std::pair<std::string, TracePath>>& traces,
                                       const TimelineOptions& opt, const fs::path& out_dir) {
  std::vector<fs::path> written;
  for (const Point& p : collect(results_dir, manifest, traces, std::max(1, opt.bins))) {
    std::vector<PlColor> cmap{{255, 255, 255}, {0, 0, 0}, {110, 110, 110}, {215, 215, 215}, {255, 255, 255, 0.85}};
    for (const Strategy& s : p.strategies) {
      PlColor c = strategy_style(s.label, s.oracle).color;
      cmap.push_back(c);
      c.a = 0.22;
      cmap.push_back(c);
    }
    fs::create_directories(out_dir);
    const auto files = draw_figure(out_dir / ("timeline-" + file_safe(p.folder)), opt.formats, opt.width, opt.height,
                                   cmap, [&](PlplotFigure& out) { draw(out, p, manifest); });
    written.insert(written.end(), files.begin(), files.end());
  }
  return written;
}

}  // namespace poltrack::render
