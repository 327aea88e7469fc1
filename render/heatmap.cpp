#include "render/heatmap.hpp"

#include <fmt/format.h>
#include <plstream.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "framework/format/columns.hpp"
#include "framework/format/results_layout.hpp"
#include "render/csv_table.hpp"
#include "render/labels.hpp"
#include "render/plplot_figure.hpp"
#include "render/strategy_style.hpp"

namespace poltrack::render {
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
enum : int { kWhite = 0, kBlack = 1, kGrey = 2, kCell = 3 };  // kCell: set per cell

// Viridis, sampled at five points and interpolated: perceptually ordered, readable in grey.
PlColor viridis(double f) {
  static constexpr std::array<std::array<double, 3>, 5> kStops{
      {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}}};
  const double x = std::clamp(f, 0.0, 1.0) * 4.0;
  const auto i = std::min<std::size_t>(3, static_cast<std::size_t>(x));
  const double u = x - static_cast<double>(i);
  auto mix = [&](int k) { return static_cast<int>(std::lround(kStops[i][k] + u * (kStops[i + 1][k] - kStops[i][k]))); };
  return {mix(0), mix(1), mix(2), 1.0};
}

// Category values in numeric order (sweep order unless all are numbers).
std::vector<std::string> ordered(std::vector<std::string> values) {
  const bool numeric = std::all_of(values.begin(), values.end(), [](const std::string& v) {
    const auto n = parse_number(v);
    return n && std::isfinite(*n);
  });
  if (numeric)
    std::stable_sort(values.begin(), values.end(),
                     [](const std::string& a, const std::string& b) { return *parse_number(a) < *parse_number(b); });
  return values;
}

struct Panel {
  std::string label, legend;
  std::map<std::pair<std::string, std::string>, double> means;  // (x value, y value)
};

struct Map {
  std::string variant, x_axis, y_axis, metric;
  std::vector<std::string> xs, ys;
  std::vector<Panel> panels;
  double lo = kNaN, hi = kNaN;
  bool log = false;
  double fraction(double v) const {
    if (!(hi > lo)) return 0.5;
    return log ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo)) : (v - lo) / (hi - lo);
  }
};

// The rows of one variant, read once.
struct Row {
  std::string variant, label;
  bool oracle = false;
  std::vector<std::string> axes;
  const ManifestStrategy* strategy = nullptr;
  std::size_t index = 0;
};

std::vector<Row> rows_of(const CsvTable& t, const Manifest& manifest, const std::vector<std::string>& axes) {
  std::vector<std::size_t> cols;
  for (const auto& a : axes) cols.push_back(t.column(a));
  const std::size_t c_variant = t.column(columns::variant), c_point = t.column(columns::point),
                    c_label = t.column(columns::strategy), c_oracle = t.column(columns::oracle);
  std::vector<Row> rows;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    Row row{t.cell(r, c_variant), t.cell(r, c_label), t.cell(r, c_oracle) == "1", {}, nullptr, r};
    for (std::size_t c : cols) row.axes.push_back(t.cell(r, c));
    row.strategy = manifest.strategy(t.integer(r, c_point), row.label);
    rows.push_back(std::move(row));
  }
  return rows;
}

// The two scenario axes that vary in the variant, if exactly two do.
std::optional<std::pair<std::size_t, std::size_t>> grid_axes(const std::vector<const Row*>& rows,
                                                             const std::vector<std::string>& axes) {
  std::vector<std::size_t> varying;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    std::vector<std::string> values;
    for (const Row* r : rows)
      if (!r->axes[a].empty() && !(r->strategy && r->strategy->sweeps(axes[a])) &&
          std::find(values.begin(), values.end(), r->axes[a]) == values.end())
        values.push_back(r->axes[a]);
    if (values.size() >= 2) varying.push_back(a);
  }
  if (varying.size() != 2) return std::nullopt;
  return std::pair{varying[0], varying[1]};
}

Map map_of(const CsvTable& t, const std::vector<const Row*>& rows, const std::vector<std::string>& axes,
           std::pair<std::size_t, std::size_t> xy, const std::string& metric) {
  Map m;
  m.variant = rows.front()->variant;
  m.x_axis = axes[xy.first];
  m.y_axis = axes[xy.second];
  m.metric = metric;
  const std::size_t c_mean = t.column(columns::of(metric, columns::mean));
  std::vector<std::string> xs, ys;
  for (const Row* r : rows) {
    const std::string &x = r->axes[xy.first], &y = r->axes[xy.second];
    if (std::find(xs.begin(), xs.end(), x) == xs.end()) xs.push_back(x);
    if (std::find(ys.begin(), ys.end(), y) == ys.end()) ys.push_back(y);
    auto it = std::find_if(m.panels.begin(), m.panels.end(), [&](const Panel& p) { return p.label == r->label; });
    if (it == m.panels.end()) {
      m.panels.push_back({r->label, strategy_legend(r->label, r->oracle), {}});
      it = m.panels.end() - 1;
    }
    const double v = t.cell(r->index, c_mean).empty() ? kNaN : t.number(r->index, c_mean);
    if (std::isfinite(v)) it->means[{x, y}] = v;
  }
  m.xs = ordered(xs);
  m.ys = ordered(ys);
  for (const Panel& p : m.panels)
    for (const auto& [cell, v] : p.means) {
      m.lo = std::isnan(m.lo) ? v : std::min(m.lo, v);
      m.hi = std::isnan(m.hi) ? v : std::max(m.hi, v);
    }
  m.log = m.lo > 0 && m.hi / m.lo >= 10.0;
  return m;
}

void draw_panel(PlplotFigure& out, const Map& m, const Panel& p, double scale, bool y_labels) {
  plstream& pls = out.pls();
  const double nx = static_cast<double>(m.xs.size()), ny = static_cast<double>(m.ys.size());
  pls.wind(-0.5, nx - 0.5, -0.5, ny - 0.5);
  // The cells' numbers where they fit: shrunk to the cell's width, left out below a third of the text size.
  PLFLT vx0, vx1, vy0, vy1;
  pls.gvpd(vx0, vx1, vy0, vy1);
  pls.schr(0.0, 0.8 * scale);
  const double cell_mm = (vx1 - vx0) * out.page_width_mm() / nx, text_mm = out.text_length_mm("0.00000");
  const double cell_scale = 0.8 * scale * std::min(1.0, 0.9 * cell_mm / text_mm);
  const bool text = cell_scale >= 0.3 * scale;
  for (std::size_t i = 0; i < m.xs.size(); ++i)
    for (std::size_t j = 0; j < m.ys.size(); ++j) {
      const auto it = p.means.find({m.xs[i], m.ys[j]});
      PLFLT x[4] = {i - 0.5, i + 0.5, i + 0.5, i - 0.5}, y[4] = {j - 0.5, j - 0.5, j + 0.5, j + 0.5};
      const PlColor c = it == p.means.end() ? PlColor{200, 200, 200} : viridis(m.fraction(it->second));
      pls.scol0(kCell, c.r, c.g, c.b);
      pls.col0(kCell);
      pls.fill(4, x, y);
      if (!text || it == p.means.end()) continue;
      const double luminance = 0.299 * c.r + 0.587 * c.g + 0.114 * c.b;
      pls.col0(luminance > 140 ? kBlack : kWhite);
      pls.schr(0.0, cell_scale);
      pls.ptex(static_cast<double>(i), static_cast<double>(j) - 0.1, 1, 0, 0.5, rounded(it->second, 3).c_str());
      pls.schr(0.0, scale);
    }
  pls.col0(kBlack);
  pls.box("bc", 0.0, 0, "bc", 0.0, 0);
  pls.schr(0.0, 0.8 * scale);
  for (std::size_t i = 0; i < m.xs.size(); ++i)
    pls.mtex("b", 1.2, (static_cast<double>(i) + 0.5) / nx, 0.5, rounded_text(m.xs[i]).c_str());
  for (std::size_t j = 0; j < m.ys.size() && y_labels; ++j)
    pls.mtex("lv", 0.6, (static_cast<double>(j) + 0.5) / ny, 1.0, rounded_text(m.ys[j]).c_str());
  pls.schr(0.0, scale);
  pls.mtex("t", 0.6, 0.5, 0.5, pl_text(p.legend).c_str());
}

// The shared colour scale at the right, with five labelled ticks.
void draw_colour_bar(PlplotFigure& out, const Map& m, double top, double bottom, double scale) {
  plstream& pls = out.pls();
  pls.vpor(0.91, 0.935, bottom, top);
  pls.wind(0, 1, 0, 1);
  constexpr int kSteps = 64;
  for (int k = 0; k < kSteps; ++k) {
    const PlColor c = viridis((k + 0.5) / kSteps);
    PLFLT x[4] = {0, 1, 1, 0},
          y[4] = {k / double(kSteps), k / double(kSteps), (k + 1) / double(kSteps), (k + 1) / double(kSteps)};
    pls.scol0(kCell, c.r, c.g, c.b);
    pls.col0(kCell);
    pls.fill(4, x, y);
  }
  pls.col0(kBlack);
  pls.box("bc", 0.0, 0, "bc", 0.0, 0);
  pls.schr(0.0, 0.8 * scale);
  for (int k = 0; k <= 4; ++k) {
    const double f = k / 4.0;
    const double v =
        m.log ? std::pow(10.0, std::log10(m.lo) + f * (std::log10(m.hi) - std::log10(m.lo))) : m.lo + f * (m.hi - m.lo);
    pls.mtex("rv", 0.5, f, 0.0, rounded(v, 3).c_str());
  }
  pls.schr(0.0, scale);
}

void draw(PlplotFigure& out, const Map& m, const Manifest& manifest, int rows, int cols) {
  plstream& pls = out.pls();
  const double scale = out.char_scale(out.text_px()), lw = out.line_scale();
  pls.schr(0.0, scale);
  pls.width(1.0 * lw);
  const double left = 0.11, right = 0.86, top = 1.0 - 150.0 / out.height(), bottom = 70.0 / out.height();
  const double w = (right - left) / cols, h = (top - bottom) / rows;
  for (std::size_t k = 0; k < m.panels.size(); ++k) {
    const int r = static_cast<int>(k) / cols, c = static_cast<int>(k) % cols;
    pls.vpor(left + c * w + 0.012, left + (c + 1) * w - 0.012, top - (r + 1) * h + 0.045, top - r * h - 0.035);
    draw_panel(out, m, m.panels[k], scale, c == 0);
  }
  draw_colour_bar(out, m, top - 0.035, bottom + 0.045, scale);
  pls.vpor(left, right, bottom + 0.045, top - 0.035);
  pls.wind(0, 1, 0, 1);
  const auto unit = [&](const std::string& axis) {
    const auto u = manifest.axis_units.find(axis);
    return quantity_label(axis, u != manifest.axis_units.end() ? u->second : "");
  };
  pls.col0(kBlack);
  pls.mtex("b", 3.0, 0.5, 0.5, pl_text(unit(m.x_axis)).c_str());
  pls.mtex("l", 5.0, 0.5, 0.5, pl_text(unit(m.y_axis)).c_str());
  const auto q = manifest.metrics.find(m.metric);
  const QuantityInfo info = q != manifest.metrics.end() ? q->second : QuantityInfo{};
  pls.vpor(left, 0.935, bottom + 0.045, top);
  draw_titles(out, scale,
              fmt::format("{}{} over {} and {}{}", manifest.experiment.empty() ? "" : manifest.experiment + ": ",
                          m.metric, m.x_axis, m.y_axis, m.variant != "default" ? " — variant " + m.variant : ""),
              {quantity_label(info.definition.empty() ? m.metric : info.definition, info.unit),
               fmt::format("mean over trials per cell{}; grey: not run", m.log ? ", log colour scale" : "")});
}

}  // namespace

std::vector<fs::path> render_heatmaps(const fs::path& results_dir, const Manifest& manifest, const HeatmapOptions& opt,
                                      const fs::path& out_dir) {
  const CsvTable t = CsvTable::read(results_dir / layout::file_of(layout::Export::summary), "summary");
  std::vector<std::string> axes = manifest.axes();
  if (axes.empty())
    for (std::size_t c = t.column(columns::point) + 1; c < t.column(columns::strategy); ++c)
      axes.push_back(t.header()[c]);
  const std::vector<Row> rows = rows_of(t, manifest, axes);
  std::vector<std::string> variants;
  for (const Row& r : rows)
    if (std::find(variants.begin(), variants.end(), r.variant) == variants.end()) variants.push_back(r.variant);
  std::vector<fs::path> written;
  for (const std::string& variant : variants) {
    std::vector<const Row*> vrows;
    for (const Row& r : rows)
      if (r.variant == variant) vrows.push_back(&r);
    const auto xy = grid_axes(vrows, axes);
    if (!xy) continue;
    for (const std::string& metric : opt.metrics) {
      const Map m = map_of(t, vrows, axes, *xy, metric);
      if (std::isnan(m.lo)) continue;  // no defined mean
      const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(m.panels.size()))));
      const int rows_n =
          static_cast<int>((m.panels.size() + static_cast<std::size_t>(cols) - 1) / static_cast<std::size_t>(cols));
      const int height = std::max(650, 190 + 250 * rows_n);
      fs::create_directories(out_dir);
      const std::string stem = fmt::format("heatmap-{}-{}-{}-{}", variant, m.x_axis, m.y_axis, metric);
      const auto files = draw_figure(out_dir / stem, opt.formats, opt.width, height,
                                     {{255, 255, 255}, {0, 0, 0}, {110, 110, 110}, {0, 0, 0}},
                                     [&](PlplotFigure& out) { draw(out, m, manifest, rows_n, cols); });
      written.insert(written.end(), files.begin(), files.end());
    }
  }
  return written;
}

}  // namespace poltrack::render
