#include "render/distribution.hpp"

#include <fmt/format.h>
#include <plstream.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "framework/core/error.hpp"
#include "framework/format/file_names.hpp"
#include "framework/format/results_layout.hpp"
#include "render/bootstrap.hpp"
#include "render/csv_table.hpp"
#include "render/labels.hpp"
#include "render/plplot_figure.hpp"
#include "render/strategy_style.hpp"
#include "render/trial_values.hpp"

namespace poltrack::render {
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Strategy i is drawn in cmap0 entries kFirst + 2i (line) and kFirst + 2i + 1 (box fill).
enum : int { kWhite = 0, kBlack = 1, kGrey = 2, kGridGrey = 3, kFirst = 4 };
constexpr double kBoxAlpha = 0.25;

double quantile7(const std::vector<double>& sorted, double q) {
  const double h = q * static_cast<double>(sorted.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(h));
  const std::size_t j = std::min(i + 1, sorted.size() - 1);
  return sorted[i] + (h - static_cast<double>(i)) * (sorted[j] - sorted[i]);
}

// One strategy's box at a point.
struct Box {
  const ManifestStrategy* s = nullptr;
  StrategyStyle style;
  BoxStats stats;
  double mean = kNaN;
  MeanInterval ci;
};

}  // namespace

BoxStats box_stats(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }), values.end());
  BoxStats b;
  b.n = values.size();
  if (values.empty()) {
    b.q1 = b.median = b.q3 = b.low = b.high = kNaN;
    return b;
  }
  std::sort(values.begin(), values.end());
  b.q1 = quantile7(values, 0.25);
  b.median = quantile7(values, 0.5);
  b.q3 = quantile7(values, 0.75);
  const double reach = 1.5 * (b.q3 - b.q1);
  b.low = b.q1;
  b.high = b.q3;
  for (double v : values) {
    if (v < b.q1 - reach || v > b.q3 + reach) {
      b.outliers.push_back(v);
      continue;
    }
    b.low = std::min(b.low, v);
    b.high = std::max(b.high, v);
  }
  return b;
}

namespace {

struct Window {
  double y0 = 0, y1 = 1;
  bool log = false;
  double Y(double v) const { return log ? std::log10(v) : v; }
};

Window window_of(const std::vector<Box>& boxes) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Box& b : boxes) {
    if (b.stats.n == 0) continue;
    lo = std::min(lo, b.stats.low);
    hi = std::max(hi, b.stats.high);
    for (double v : b.stats.outliers) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  Window w;
  if (!(hi >= lo)) return w;
  w.log = lo > 0 && hi / lo >= 100.0;
  double a = w.Y(lo), z = w.Y(hi);
  if (!(z > a)) {
    const double d = w.log ? 0.5 : std::max(std::abs(a) * 0.1, 1e-3);
    a -= d;
    z += d;
  }
  w.y0 = a - 0.06 * (z - a);
  w.y1 = z + 0.06 * (z - a);
  return w;
}

void polyline(plstream& pls, std::initializer_list<std::pair<double, double>> pts) {
  std::vector<PLFLT> x, y;
  for (const auto& [px, py] : pts) {
    x.push_back(px);
    y.push_back(py);
  }
  pls.line(static_cast<PLINT>(x.size()), x.data(), y.data());
}

// Box i at x = i: the filled box, its median, whiskers with caps, outliers, the mean
// and its interval.
void draw_box(plstream& pls, const Box& b, std::size_t i, const Window& w, double lw, double scale) {
  if (b.stats.n == 0) return;
  const double x = static_cast<double>(i), half = 0.3, cap = 0.12;
  const int line = kFirst + 2 * static_cast<int>(i), fill = line + 1;
  PLFLT bx[4] = {x - half, x + half, x + half, x - half},
        by[4] = {w.Y(b.stats.q1), w.Y(b.stats.q1), w.Y(b.stats.q3), w.Y(b.stats.q3)};
  pls.col0(fill);
  pls.fill(4, bx, by);
  pls.col0(line);
  pls.width(1.2 * lw);
  pls.lsty(b.style.line_style);
  polyline(pls, {{x - half, by[0]}, {x + half, by[0]}, {x + half, by[2]}, {x - half, by[2]}, {x - half, by[0]}});
  polyline(pls, {{x, w.Y(b.stats.q1)}, {x, w.Y(b.stats.low)}});
  polyline(pls, {{x, w.Y(b.stats.q3)}, {x, w.Y(b.stats.high)}});
  pls.lsty(1);
  polyline(pls, {{x - cap, w.Y(b.stats.low)}, {x + cap, w.Y(b.stats.low)}});
  polyline(pls, {{x - cap, w.Y(b.stats.high)}, {x + cap, w.Y(b.stats.high)}});
  pls.width(2.6 * lw);
  polyline(pls, {{x - half, w.Y(b.stats.median)}, {x + half, w.Y(b.stats.median)}});
  pls.width(1.0 * lw);
  std::vector<PLFLT> ox(b.stats.outliers.size(), x), oy;
  for (double v : b.stats.outliers) oy.push_back(w.Y(v));
  pls.ssym(0.0, 0.6 * scale);
  if (!ox.empty()) pls.poin(static_cast<PLINT>(ox.size()), ox.data(), oy.data(), 4);  // Hershey's small circle
  pls.ssym(0.0, 1.0);
  pls.col0(kBlack);
  pls.width(1.6 * lw);
  if (b.ci.defined()) polyline(pls, {{x + 0.06, w.Y(b.ci.lo)}, {x + 0.06, w.Y(b.ci.hi)}});
  pls.col0(line);
  pls.schr(0.0, 1.1 * scale);
  if (std::isfinite(b.mean)) {
    PLFLT mx[1] = {x + 0.06}, my[1] = {w.Y(b.mean)};
    pls.string(1, mx, my, b.style.marker.c_str());
  }
  pls.schr(0.0, scale);
}

std::string category(const Box& b) {
  return fmt::format("{} (n={})", strategy_legend(b.s->label, b.s->oracle), b.stats.n);
}

struct Figure {
  const Manifest& manifest;
  std::int64_t point;
  std::string metric;
  std::vector<Box> boxes;
};

void draw(PlplotFigure& out, const Figure& fig) {
  plstream& pls = out.pls();
  const double scale = out.char_scale(out.text_px()), lw = out.line_scale();
  pls.schr(0.0, scale);
  // Room below for the strategies' names, written upward.
  double longest = 0;
  for (const Box& b : fig.boxes) longest = std::max(longest, out.text_length_mm(pl_text(category(b))));
  const double bottom = std::clamp(0.04 + (longest + 2.0) / out.page_height_mm(), 0.12, 0.5);
  pls.vpor(0.11, 0.97, bottom, 0.87);
  const Window w = window_of(fig.boxes);
  pls.wind(-0.6, static_cast<double>(fig.boxes.size()) - 0.4, w.y0, w.y1);
  pls.col0(kGridGrey);
  pls.width(0.6 * lw);
  pls.box("", 0.0, 0, w.log ? "gl" : "g", 0.0, 0);
  for (std::size_t i = 0; i < fig.boxes.size(); ++i) draw_box(pls, fig.boxes[i], i, w, lw, scale);
  pls.col0(kBlack);
  pls.width(1.0 * lw);
  const bool y_own = w.log && label_short_log_axis(out, 'y', w.y0, w.y1);
  pls.box("bc", 0.0, 0, w.log ? (y_own ? "bcstlv" : "bcnstlv") : "bcnstv", 0.0, 0);
  const double n = static_cast<double>(fig.boxes.size());
  for (std::size_t i = 0; i < fig.boxes.size(); ++i)
    pls.mtex("bv", 0.7, (static_cast<double>(i) + 0.6) / (n + 0.2), 1.0, pl_text(category(fig.boxes[i])).c_str());
  const auto q = fig.manifest.metrics.find(fig.metric);
  const auto p = fig.manifest.properties.find(fig.metric);
  const QuantityInfo info = q != fig.manifest.metrics.end()      ? q->second
                            : p != fig.manifest.properties.end() ? p->second
                                                                 : QuantityInfo{};
  pls.mtex("l", w.log && !y_own ? 4.2 : 5.2, 0.5, 0.5,
           pl_text(quantity_label(short_definition(info.definition, fig.metric), info.unit)).c_str());
  const std::optional<ManifestPoint> mp = fig.manifest.point(fig.point);
  std::string where = fmt::format("point {}", fig.point);
  if (mp && !mp->variant.empty() && mp->variant != "default") where += ", variant " + mp->variant;
  if (mp && !mp->axes.empty()) where += ": " + sweep_text(mp->axes, fig.manifest.axis_units);
  draw_titles(out, scale,
              fmt::format("{}{} over trials", fig.manifest.experiment.empty() ? "" : fig.manifest.experiment + ": ",
                          fig.metric),
              {where, fmt::format("box: quartiles and median, whiskers to 1.5 IQR; marker: mean, black bar: 95% BCa "
                                  "bootstrap CI of the mean (none under {} values)",
                                  kMinValuesForInterval)});
}

void check(const DistributionOptions& opt, const fs::path& csv, const Manifest& manifest) {
  if (opt.width < 200 || opt.height < 200 || opt.width > 20000 || opt.height > 20000)
    throw Error(ErrorCategory::bad_input,
                fmt::format("distribution figure size {}x{} out of range (200 .. 20000 px)", opt.width, opt.height));
  const CsvReader header(csv, "trials table");
  for (const std::string& m : opt.metrics)
    if (!header.find(m)) {
      std::string valid;
      for (const auto& [name, info] : manifest.metrics) valid += (valid.empty() ? "" : ", ") + name;
      throw Error(ErrorCategory::bad_input, fmt::format("{}: no metric '{}'; valid: {}", csv.string(), m, valid));
    }
}

}  // namespace

namespace {

// The boxes of every strategy at `point`.
std::vector<Box> boxes_of(const Manifest& manifest, const TrialValues& values, std::int64_t point,
                          const std::string& metric) {
  std::vector<Box> boxes;
  for (const ManifestStrategy& s : manifest.strategies) {
    if (s.point != point) continue;
    Box b;
    b.s = &s;
    b.style = strategy_style(s.label, s.oracle);
    const std::vector<double>& v = values.of(point, s.label, metric);
    b.stats = box_stats(v);
    double sum = 0;
    for (double x : v) sum += x;
    b.mean = v.empty() ? kNaN : sum / static_cast<double>(v.size());
    b.ci = mean_interval_of(values, point, s.label, metric);
    boxes.push_back(std::move(b));
  }
  return boxes;
}

// distribution-<point>-<metric>, the point named as its traces' folder is.
std::string stem_of(const Manifest& manifest, std::int64_t point, const std::string& metric) {
  const std::optional<ManifestPoint> mp = manifest.point(point);
  std::vector<AxisText> axes;
  if (mp)
    for (const SweepValue& a : mp->axes) {
      const auto u = manifest.axis_units.find(a.axis);
      axes.push_back({a.axis, a.value, u != manifest.axis_units.end() ? u->second : ""});
    }
  return fmt::format("distribution-{}-{}", point_file_name(point, mp ? mp->variant : "default", axes), metric);
}

std::vector<fs::path> draw_distribution(const Figure& fig, const DistributionOptions& opt, const fs::path& out_dir) {
  std::vector<PlColor> cmap{{255, 255, 255}, {0, 0, 0}, {110, 110, 110}, {215, 215, 215}};
  for (const Box& b : fig.boxes) {
    PlColor f = b.style.color;
    f.a = kBoxAlpha;
    cmap.push_back(b.style.color);
    cmap.push_back(f);
  }
  return draw_figure(out_dir / stem_of(fig.manifest, fig.point, fig.metric), opt.formats, opt.width, opt.height, cmap,
                     [&](PlplotFigure& out) { draw(out, fig); });
}

}  // namespace

std::vector<fs::path> render_distributions(const fs::path& results_dir, const Manifest& manifest,
                                           const DistributionOptions& opt, const fs::path& out_dir) {
  const std::string_view file = layout::file_of(layout::Export::trials);
  if (!manifest.lists(file)) return {};
  check(opt, results_dir / file, manifest);
  const TrialValues values = TrialValues::read(results_dir / file, opt.metrics);
  std::vector<std::int64_t> points;
  for (const ManifestStrategy& s : manifest.strategies)
    if (std::find(points.begin(), points.end(), s.point) == points.end()) points.push_back(s.point);
  std::vector<fs::path> written;
  fs::create_directories(out_dir);
  for (const std::int64_t point : points)
    for (const std::string& metric : opt.metrics) {
      const Figure fig{manifest, point, metric, boxes_of(manifest, values, point, metric)};
      if (std::all_of(fig.boxes.begin(), fig.boxes.end(), [](const Box& b) { return b.stats.n == 0; })) continue;
      const auto files = draw_distribution(fig, opt, out_dir);
      written.insert(written.end(), files.begin(), files.end());
    }
  return written;
}

}  // namespace poltrack::render
