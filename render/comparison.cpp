#include "render/comparison.hpp"
#include "framework/core/error.hpp"
#include "framework/format/columns.hpp"
#include "framework/format/results_layout.hpp"

#include <fmt/format.h>
#include <plstream.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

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
// cmap0 layout of the comparison figures.
// Line i is drawn in cmap0 entry kLine0 + 2i, its band in kLine0 + 2i + 1.
enum : int { kWhite = 0, kBlack = 1, kGrey = 2, kGridGrey = 3, kLegendBg = 4, kLine0 = 5 };
int line_color(std::size_t i) { return kLine0 + 2 * static_cast<int>(i); }
int band_color(std::size_t i) { return kLine0 + 2 * static_cast<int>(i) + 1; }

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

struct MetricColumns {
  std::string name, unit, definition;
  std::size_t mean = 0, lo = 0, hi = 0;
  std::optional<std::size_t> n;  // summary's M_n, values behind the mean
  bool per_trial = false;        // trials.csv has its values: a bootstrap interval
};

struct Row {
  std::size_t index = 0;  // in the table
  std::int64_t point = 0;
  std::string variant, label;
  const ManifestStrategy* strategy = nullptr;  // the manifest's, when it has it
  bool oracle = false;
  std::int64_t trials = -1;
  std::vector<std::string> axes;
};

// Whether `axis` is one of the row's strategy's own parameters (not a scenario axis).
bool own_axis(const Row& r, const std::string& axis) { return r.strategy && r.strategy->sweeps(axis); }

struct Point {
  double x = 0, mean = kNaN, lo = kNaN, hi = kNaN;
  std::int64_t n = -1;  // values behind the mean; -1 unknown
  bool too_few() const { return n >= 0 && n < static_cast<std::int64_t>(kMinValuesForInterval); }
};

struct Line {
  std::string key, legend;
  StrategyStyle style;
  std::vector<std::size_t> rows;  // rows of the summary, one per x
  std::vector<Point> points;      // sorted by x
};

std::string metric_list(const std::vector<std::string>& names) { return join(names, ", "); }

// Metric names with summary columns M_mean, M_ci95_lo, M_ci95_hi.
std::vector<std::string> metrics_in_header(const CsvTable& t) {
  std::vector<std::string> out;
  const std::string mean = columns::of("", columns::mean);  // "_mean"
  for (const auto& h : t.header())
    if (h.size() > mean.size() && h.compare(h.size() - mean.size(), mean.size(), mean) == 0) {
      const std::string m = h.substr(0, h.size() - mean.size());
      if (t.find(columns::of(m, columns::ci95_lo)) && t.find(columns::of(m, columns::ci95_hi))) out.push_back(m);
    }
  return out;
}

double pad_lo(double lo, double hi, double f) { return lo - f * (hi - lo); }
double pad_hi(double lo, double hi, double f) { return hi + f * (hi - lo); }

struct Frame {
  double x0, x1, y0, y1;  // world window (log10 values on log axes)
  bool xlog, ylog;
  double fx(double x) const { return (x - x0) / (x1 - x0); }
  double fy(double y) const { return (y - y0) / (y1 - y0); }
  double X(double x) const { return xlog ? std::log10(x) : x; }  // data to world
  double Y(double y) const { return ylog ? std::log10(y) : y; }
};

}  // namespace

namespace {

void check_options(const ComparisonOptions& opt) {
  if (opt.width < 200 || opt.height < 200 || opt.width > 20000 || opt.height > 20000)
    throw Error(ErrorCategory::bad_input,
                fmt::format("comparison figure size {}x{} out of range (200 .. 20000 px)", opt.width, opt.height));
  if (opt.metrics.empty()) throw Error(ErrorCategory::bad_input, "no metric asked for the comparison figures");
}

void check_metrics(const ComparisonOptions& opt, const std::vector<std::string>& valid) {
  for (const auto& m : opt.metrics)
    if (std::find(valid.begin(), valid.end(), m) == valid.end())
      throw Error(ErrorCategory::bad_input, fmt::format("unknown metric '{}'; valid: {}", m, metric_list(valid)));
}

// Axis columns: the manifest's config.axes, else those between "point" and "strategy".
std::vector<std::string> axes_of(const Manifest& manifest, const CsvTable& t, const ComparisonOptions& opt) {
  std::vector<std::string> axes = manifest.axes();
  if (axes.empty()) {
    const std::size_t p = t.column(columns::point), s = t.column(columns::strategy);
    for (std::size_t c = p + 1; c < s; ++c) axes.push_back(t.header()[c]);
  }
  for (const auto& a : opt.axes)
    if (std::find(axes.begin(), axes.end(), a) == axes.end())
      throw Error(ErrorCategory::bad_input, fmt::format("unknown sweep axis '{}'; axes of this run: {}", a,
                                                        axes.empty() ? "none" : join(axes, ", ")));
  return axes;
}

// The metric's unit and definition: the manifest's metrics, then (a manifest with
// metrics) its properties, whose uncensored ones have means and intervals too.
const QuantityInfo* quantity(const Manifest& manifest, const std::string& name) {
  if (manifest.metrics.empty()) return nullptr;
  for (const auto* q : {&manifest.metrics, &manifest.properties})
    if (const auto it = q->find(name); it != q->end()) return &it->second;
  return nullptr;
}

std::vector<MetricColumns> metric_columns_of(const CsvTable& t, const ComparisonOptions& opt,
                                             const Manifest& manifest) {
  std::vector<MetricColumns> metrics;
  for (const auto& m : opt.metrics) {
    MetricColumns mc{m,
                     "",
                     "",
                     t.column(columns::of(m, columns::mean)),
                     t.column(columns::of(m, columns::ci95_lo)),
                     t.column(columns::of(m, columns::ci95_hi)),
                     t.find(columns::of(m, columns::n))};
    if (const QuantityInfo* q = quantity(manifest, m)) {
      mc.unit = q->unit;
      mc.definition = q->definition;
    }
    metrics.push_back(mc);
  }
  return metrics;
}

// A number, or NaN where the cell is empty (a property the row's plugins do not declare).
double value_or_nan(const CsvTable& t, std::size_t r, std::size_t c) {
  return t.cell(r, c).empty() ? std::numeric_limits<double>::quiet_NaN() : t.number(r, c);
}

// Rows, checked whole before anything is drawn, and the variants in order.
void read_rows(const CsvTable& t, const Manifest& manifest, const std::vector<std::string>& axes,
               const std::vector<MetricColumns>& metrics, std::vector<Row>& rows, std::vector<std::string>& variants) {
  std::vector<std::size_t> axis_col;
  for (const auto& a : axes) axis_col.push_back(t.column(a));
  const std::size_t c_variant = t.column(columns::variant), c_point = t.column(columns::point),
                    c_label = t.column(columns::strategy), c_oracle = t.column(columns::oracle);
  const std::optional<std::size_t> c_trials = t.find(columns::trials);
  for (std::size_t r = 0; r < t.rows(); ++r) {
    Row row;
    row.index = r;
    row.variant = t.cell(r, c_variant);
    if (row.variant.empty()) t.fail(r, "empty variant");
    const std::int64_t point = t.integer(r, c_point);
    row.point = point;
    row.label = t.cell(r, c_label);
    if (row.label.empty()) t.fail(r, "empty strategy label");
    row.strategy = manifest.strategy(point, row.label);
    const std::string& o = t.cell(r, c_oracle);
    if (o != "0" && o != "1") t.fail(r, fmt::format("column 'oracle': '{}' is not 0 or 1", o));
    row.oracle = o == "1";
    if (c_trials) row.trials = t.integer(r, *c_trials);
    for (std::size_t c : axis_col) row.axes.push_back(t.cell(r, c));
    for (const auto& m : metrics) {
      value_or_nan(t, r, m.mean);
      value_or_nan(t, r, m.lo);
      value_or_nan(t, r, m.hi);
    }
    if (std::find(variants.begin(), variants.end(), row.variant) == variants.end()) variants.push_back(row.variant);
    rows.push_back(std::move(row));
  }
}

// Scenario-axis values that vary in the variant (they split the lines).
std::vector<bool> varying_axes(const std::vector<const Row*>& vrows, const std::vector<std::string>& axes) {
  std::vector<bool> varies(axes.size(), false);
  for (std::size_t b = 0; b < axes.size(); ++b) {
    std::set<std::string> vals;
    for (const Row* r : vrows)
      if (!r->axes[b].empty() && !own_axis(*r, axes[b])) vals.insert(r->axes[b]);
    varies[b] = vals.size() >= 2;
  }
  return varies;
}

// The values of axis a in sweep order and one line per strategy (and other varying axes).
struct AxisLines {
  std::vector<std::string> xvals;
  std::vector<Line> lines;
};

// A row's line: its label and the values of the other axes; `others` gets those that vary.
std::string line_key(const Row& r, const std::string& label, const std::vector<std::string>& axes, std::size_t a,
                     const std::vector<bool>& varies, std::vector<std::string>& others) {
  std::string key = label;
  for (std::size_t b = 0; b < axes.size(); ++b) {
    if (b == a || r.axes[b].empty() || own_axis(r, axes[b])) continue;
    key += "\x1f" + axes[b] + "=" + r.axes[b];
    if (varies[b]) others.push_back(axes[b] + "=" + r.axes[b]);
  }
  return key;
}

AxisLines lines_of(const CsvTable& t, const std::vector<Row>& rows, const std::vector<const Row*>& vrows,
                   const std::vector<std::string>& axes, std::size_t a, const std::vector<bool>& varies,
                   const std::string& variant) {
  AxisLines out;
  for (const Row* r : vrows) {
    const std::string& v = r->axes[a];
    if (v.empty()) continue;
    if (std::find(out.xvals.begin(), out.xvals.end(), v) == out.xvals.end()) out.xvals.push_back(v);
    const std::string label = own_axis(*r, axes[a]) ? r->strategy->label_without(axes[a]) : r->label;
    std::vector<std::string> others;
    const std::string key = line_key(*r, label, axes, a, varies, others);
    auto it = std::find_if(out.lines.begin(), out.lines.end(), [&](const Line& l) { return l.key == key; });
    if (it == out.lines.end()) {
      Line l;
      l.key = key;
      l.legend = strategy_legend(label, r->oracle) + (others.empty() ? "" : ", " + join(others, ", "));
      l.style = strategy_style(label, r->oracle);
      // Lines of one label split by another axis: one colour, a dash each.
      if (!others.empty()) l.style.line_style = 1 + static_cast<int>(out.lines.size() % 8);
      out.lines.push_back(std::move(l));
      it = out.lines.end() - 1;
    }
    for (std::size_t prev : it->rows)
      if (rows[prev].axes[a] == v)
        t.fail(r->index, fmt::format("a second row of '{}' at {}={} in variant '{}' (first on line {})", it->legend,
                                     axes[a], v, variant, t.line(prev)));
    it->rows.push_back(r->index);
  }
  return out;
}

// A numeric axis, or categories in sweep order.
struct XAxis {
  bool numeric = true;
  std::vector<std::string> values;
  std::vector<double> numbers;
  double min = 0, max = 0;
  double of(const std::string& v) const {
    const std::size_t i = static_cast<std::size_t>(std::find(values.begin(), values.end(), v) - values.begin());
    return numeric ? numbers[i] : static_cast<double>(i);
  }
};

XAxis x_axis_of(const std::vector<std::string>& xvals) {
  XAxis x;
  x.values = xvals;
  for (const auto& v : xvals) {
    const auto n = parse_number(v);
    if (!n || !std::isfinite(*n)) {
      x.numeric = false;
      x.numbers.clear();
      break;
    }
    x.numbers.push_back(*n);
  }
  x.min = x.numeric ? *std::min_element(x.numbers.begin(), x.numbers.end()) : 0.0;
  x.max = x.numeric ? *std::max_element(x.numbers.begin(), x.numbers.end()) : xvals.size() - 1.0;
  return x;
}

// Everything one comparison figure is drawn from.
struct Figure {
  const CsvTable& t;
  const std::vector<Row>& rows;
  std::vector<Line> lines;
  const XAxis& x;
  const std::string& axis;
  const MetricColumns& m;
  const std::string& variant;
  bool several_variants;
  std::int64_t trials_min, trials_max;
  const std::map<std::string, std::string>& axis_units;
  const std::string& experiment;
  const TrialValues* values;  // trials.csv's, when the folder lists it
};

// The lines' points of metric m, sorted by x; the finite means, lows and highs.
void fill_points(Figure& fig, std::size_t a, std::vector<double>& means, std::vector<double>& los,
                 std::vector<double>& his) {
  for (Line& l : fig.lines) {
    l.points.clear();
    for (std::size_t r : l.rows) {
      Point p;
      const Row& row = fig.rows[r];
      p.x = fig.x.of(row.axes[a]);
      p.mean = value_or_nan(fig.t, r, fig.m.mean);
      if (fig.values && fig.m.per_trial) {
        const MeanInterval iv = mean_interval_of(*fig.values, row.point, row.label, fig.m.name);
        p.lo = iv.lo;
        p.hi = iv.hi;
        p.n = static_cast<std::int64_t>(iv.n);
      } else {
        p.lo = value_or_nan(fig.t, r, fig.m.lo);
        p.hi = value_or_nan(fig.t, r, fig.m.hi);
        p.n = fig.m.n ? static_cast<std::int64_t>(value_or_nan(fig.t, r, *fig.m.n)) : row.trials;
      }
      if (!std::isfinite(p.mean)) p.mean = kNaN;
      if (!std::isfinite(p.lo) || !std::isfinite(p.hi) || p.too_few()) p.lo = p.hi = kNaN;
      l.points.push_back(p);
      if (std::isfinite(p.mean)) means.push_back(p.mean);
      if (std::isfinite(p.lo)) {
        los.push_back(p.lo);
        his.push_back(p.hi);
      }
    }
    std::stable_sort(l.points.begin(), l.points.end(), [](const Point& p, const Point& q) { return p.x < q.x; });
  }
}

bool x_is_log(const XAxis& x, const ComparisonOptions& opt, const std::string& stem, const std::string& axis) {
  if (x.numeric && opt.x_scale == AxisScale::log) {
    if (x.min <= 0)
      throw Error(ErrorCategory::bad_input,
                  fmt::format("{}.png: a log x scale needs positive values of {} (it has {})", stem, axis, x.min));
    return true;
  }
  return x.numeric && opt.x_scale == AxisScale::automatic && x.min > 0 && x.max / x.min >= 10.0;
}

// The world window: the x range padded (categories at integers), the y range of the
// means and bands padded, on a log y scale when asked or when it spans a decade.
Frame frame_of(const Figure& fig, const ComparisonOptions& opt, const std::string& stem, bool xlog,
               const std::vector<double>& means, const std::vector<double>& los, const std::vector<double>& his) {
  const double mean_min = means.empty() ? kNaN : *std::min_element(means.begin(), means.end());
  const double lo_min = los.empty() ? kNaN : *std::min_element(los.begin(), los.end());
  double ylo = means.empty() ? 0.0 : mean_min,
         yhi = means.empty() ? 1.0 : *std::max_element(means.begin(), means.end());
  bool ylog = false;
  if (opt.y_scale == AxisScale::log) {
    if (means.empty() || mean_min <= 0)
      throw Error(ErrorCategory::bad_input,
                  fmt::format("{}.png: a log y scale needs positive means of {}{}", stem, fig.m.name,
                              means.empty() ? " (all undefined)" : fmt::format(" (it has {})", mean_min)));
    ylog = true;
  } else if (opt.y_scale == AxisScale::automatic && !means.empty() && mean_min > 0 && (los.empty() || lo_min > 0)) {
    const double top = std::max(yhi, his.empty() ? yhi : *std::max_element(his.begin(), his.end()));
    const double bottom = std::min(mean_min, los.empty() ? mean_min : lo_min);
    ylog = top / bottom >= 10.0;
  }
  for (double v : los)
    if (!ylog || v > 0) ylo = std::min(ylo, v);
  for (double v : his) yhi = std::max(yhi, v);

  Frame f{};
  f.xlog = xlog;
  f.ylog = ylog;
  if (fig.x.numeric) {
    f.x0 = pad_lo(f.X(fig.x.min), f.X(fig.x.max), 0.04);
    f.x1 = pad_hi(f.X(fig.x.min), f.X(fig.x.max), 0.04);
  } else {
    f.x0 = -0.5;
    f.x1 = fig.x.values.size() - 0.5;
  }
  double wy0 = f.Y(ylo), wy1 = f.Y(yhi);
  if (!(wy1 > wy0)) {
    const double d = ylog ? 0.5 : std::max(std::abs(wy0) * 0.1, 1e-3);
    wy0 -= d;
    wy1 += d;
  }
  f.y0 = pad_lo(wy0, wy1, 0.06);
  f.y1 = pad_hi(wy0, wy1, 0.06);
  return f;
}

std::vector<LegendEntry> legend_entries(const std::vector<Line>& lines, double lw) {
  std::vector<LegendEntry> entries;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    LegendEntry e;
    e.text = lines[i].legend;
    e.line_color = line_color(i);
    e.line_style = lines[i].style.line_style;
    const bool banded =
        std::any_of(lines[i].points.begin(), lines[i].points.end(), [](const Point& p) { return std::isfinite(p.lo); });
    e.box_color = banded ? band_color(i) : -1;  // a band in the legend only for a line that has one
    e.line_width = 2.0 * lw * lines[i].style.width;
    e.symbol = lines[i].style.marker;
    entries.push_back(e);
  }
  return entries;
}

// Points along every line and band edge in viewport fractions, for the legend to avoid.
std::vector<std::pair<double, double>> legend_samples(const std::vector<Line>& lines, const Frame& fr) {
  std::vector<std::pair<double, double>> pts;
  for (const Line& l : lines)
    for (std::size_t i = 0; i < l.points.size(); ++i) {
      const Point& p = l.points[i];
      auto add = [&](double y) {
        if (std::isfinite(y) && (!fr.ylog || y > 0)) pts.emplace_back(fr.fx(fr.X(p.x)), fr.fy(fr.Y(y)));
      };
      add(p.mean);
      add(p.lo);
      add(p.hi);
      if (i + 1 < l.points.size()) {
        const Point& q = l.points[i + 1];
        for (double s = 0.05; s < 1.0; s += 0.05) {
          for (auto [ya, yb] : {std::pair{p.mean, q.mean}, std::pair{p.lo, q.lo}, std::pair{p.hi, q.hi}})
            if (std::isfinite(ya) && std::isfinite(yb) && (!fr.ylog || (ya > 0 && yb > 0)))
              pts.emplace_back(fr.fx(fr.X(p.x) + s * (fr.X(q.x) - fr.X(p.x))),
                               fr.fy(fr.Y(ya) + s * (fr.Y(yb) - fr.Y(ya))));
        }
      }
    }
  return pts;
}

// The 95% CI bands: a filled polygon over each run of finite intervals, an error bar
// for a lone point.
void draw_bands(plstream& pls, const std::vector<Line>& lines, const Frame& f, double lw) {
  auto ylo_w = [&](double v) { return f.ylog ? (v > 0 ? std::log10(v) : f.y0 - 1.0) : v; };
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& pts = lines[i].points;
    pls.col0(band_color(i));
    std::size_t s = 0;
    while (s < pts.size()) {
      if (!std::isfinite(pts[s].lo)) {
        ++s;
        continue;
      }
      std::size_t e = s;
      while (e + 1 < pts.size() && std::isfinite(pts[e + 1].lo)) ++e;
      if (e > s) {
        std::vector<PLFLT> px, py;
        for (std::size_t k = s; k <= e; ++k) {
          px.push_back(f.X(pts[k].x));
          py.push_back(std::max(ylo_w(pts[k].lo), f.y0 - 1.0));
        }
        for (std::size_t k = e + 1; k-- > s;) {
          px.push_back(f.X(pts[k].x));
          py.push_back(f.Y(pts[k].hi));
        }
        pls.fill(static_cast<PLINT>(px.size()), px.data(), py.data());
      } else {  // a lone point: an error bar
        PLFLT bx[2] = {f.X(pts[s].x), f.X(pts[s].x)}, by[2] = {std::max(ylo_w(pts[s].lo), f.y0), f.Y(pts[s].hi)};
        pls.col0(line_color(i));
        pls.width(1.0 * lw);
        pls.line(2, bx, by);
        pls.col0(band_color(i));
      }
      s = e + 1;
    }
  }
}

// The means as lines (broken where undefined) with a marker at each.
void draw_means(plstream& pls, const std::vector<Line>& lines, const std::vector<LegendEntry>& entries,
                const Frame& f) {
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& pts = lines[i].points;
    pls.col0(entries[i].line_color);
    pls.lsty(entries[i].line_style);
    pls.width(entries[i].line_width);
    std::vector<PLFLT> px, py;
    auto flush = [&] {
      if (px.size() >= 2) pls.line(static_cast<PLINT>(px.size()), px.data(), py.data());
      px.clear();
      py.clear();
    };
    for (const Point& p : pts) {
      if (!std::isfinite(p.mean)) {
        flush();
        continue;
      }
      px.push_back(f.X(p.x));
      py.push_back(f.Y(p.mean));
    }
    flush();
    pls.lsty(1);
    std::vector<PLFLT> mx, my;
    for (const Point& p : pts)
      if (std::isfinite(p.mean)) {
        mx.push_back(f.X(p.x));
        my.push_back(f.Y(p.mean));
      }
    if (!mx.empty()) pls.string(static_cast<PLINT>(mx.size()), mx.data(), my.data(), entries[i].symbol.c_str());
  }
}

// Points with too few values for an interval: their n beside the marker.
bool mark_too_few(plstream& pls, const std::vector<Line>& lines, const std::vector<LegendEntry>& entries,
                  const Frame& f, double scale) {
  bool any = false;
  pls.schr(0.0, 0.75 * scale);
  for (std::size_t i = 0; i < lines.size(); ++i)
    for (const Point& p : lines[i].points) {
      if (!std::isfinite(p.mean) || !p.too_few()) continue;
      any = true;
      pls.col0(entries[i].line_color);
      pls.ptex(f.X(p.x) + 0.012 * (f.x1 - f.x0), f.Y(p.mean) + 0.015 * (f.y1 - f.y0), 1, 0, 0.0,
               fmt::format("n={}", p.n).c_str());
    }
  pls.schr(0.0, scale);
  return any;
}

// The axes (numbered by PLplot unless a short log axis is labelled by us) and the
// category labels; true when the y axis got our own labels.
bool draw_frame(PlplotFigure& out, const Figure& fig, const Frame& f, double lw) {
  plstream& pls = out.pls();
  const bool numeric = fig.x.numeric;
  std::string xopt = numeric ? (f.xlog ? "bcnstl" : "bcnst") : "bct";
  std::string yopt = f.ylog ? "bcnstlv" : "bcnstv";
  pls.width(1.0 * lw);
  pls.col0(kBlack);
  const bool x_own = f.xlog && label_short_log_axis(out, 'x', f.x0, f.x1);
  const bool y_own = f.ylog && label_short_log_axis(out, 'y', f.y0, f.y1);
  if (x_own) xopt.erase(xopt.find('n'), 1);
  if (y_own) yopt.erase(yopt.find('n'), 1);
  pls.box(xopt.c_str(), numeric ? 0.0 : 1.0, numeric ? 0 : 1, yopt.c_str(), 0.0, 0);
  if (!numeric)
    for (std::size_t i = 0; i < fig.x.values.size(); ++i)
      pls.mtex("b", 1.6, (i + 0.5) / fig.x.values.size(), 0.5, pl_text(fig.x.values[i]).c_str());
  return y_own;
}

// The axis titles and the figure's titles.
void draw_titles_of(PlplotFigure& out, const Figure& fig, const Frame& f, double scale, bool y_own, bool too_few) {
  plstream& pls = out.pls();
  pls.col0(kBlack);
  const auto unit_it = fig.axis_units.find(fig.axis);
  const std::string xlabel = quantity_label(fig.axis, unit_it != fig.axis_units.end() ? unit_it->second : "");
  const std::string ylabel = quantity_label(short_definition(fig.m.definition, fig.m.name), fig.m.unit);
  pls.mtex("b", 3.4, 0.5, 0.5, pl_text(xlabel).c_str());
  pls.mtex("l", f.ylog && !y_own ? 4.2 : 5.2, 0.5, 0.5, pl_text(ylabel).c_str());
  const std::string title =
      fmt::format("{}{} vs {}{}", fig.experiment.empty() ? "" : fig.experiment + ": ", fig.m.name, fig.axis,
                  fig.several_variants || fig.variant != "default" ? " — variant " + fig.variant : "");
  std::string trials_text;
  if (fig.trials_min >= 0)
    trials_text = fig.trials_min == fig.trials_max ? fmt::format(" of {} trials", fig.trials_min)
                                                   : fmt::format(" of {}–{} trials", fig.trials_min, fig.trials_max);
  const std::string band = fig.values && fig.m.per_trial
                               ? fmt::format("band: 95% bootstrap CI of the mean ({} resamples)", kBootstrapResamples)
                               : std::string("band: 95% Student-t CI of the mean");
  std::vector<std::string> parts{fig.m.definition.empty() ? fig.m.name : fig.m.definition,
                                 fmt::format("line: mean{}, {}", trials_text, band)};
  if (too_few) parts.push_back(fmt::format("no band under {} values (n shown)", kMinValuesForInterval));
  draw_titles(out, scale, title, parts);
}

// " (under sbplx)" for a line whose every mean is another's, drawn earlier and so hidden
// under this one's markers: the legend says where it is.
void note_coincident(std::vector<Line>& lines, const Frame& f) {
  const double tol = 2e-3 * (f.y1 - f.y0);
  std::vector<std::string> notes(lines.size());
  for (std::size_t i = 0; i < lines.size(); ++i)
    for (std::size_t j = lines.size(); j-- > i + 1;) {  // the last drawn over it
      const auto& a = lines[i].points;
      const auto& b = lines[j].points;
      bool same = a.size() == b.size() && !a.empty();
      for (std::size_t k = 0; same && k < a.size(); ++k)
        same = a[k].x == b[k].x && std::isfinite(a[k].mean) && std::isfinite(b[k].mean) &&
               std::abs(f.Y(a[k].mean) - f.Y(b[k].mean)) <= tol;
      if (same) {
        notes[i] = " (under " + lines[j].legend + ")";
        break;
      }
    }
  for (std::size_t i = 0; i < lines.size(); ++i) lines[i].legend += notes[i];
}

std::vector<fs::path> draw_comparison(Figure& fig, std::size_t a, const ComparisonOptions& opt,
                                      const fs::path& out_dir) {
  const std::string stem = fmt::format("comparison-{}-{}-{}", fig.variant, fig.axis, fig.m.name);
  const bool xlog = x_is_log(fig.x, opt, stem, fig.axis);
  std::vector<double> means, los, his;
  fill_points(fig, a, means, los, his);
  const Frame frame = frame_of(fig, opt, stem, xlog, means, los, his);
  note_coincident(fig.lines, frame);

  fs::create_directories(out_dir);
  std::vector<PlColor> cmap{{255, 255, 255}, {0, 0, 0}, {110, 110, 110}, {215, 215, 215}, {255, 255, 255, 0.85}};
  for (const Line& l : fig.lines) {
    PlColor band = l.style.color;
    band.a = kComparisonBandAlpha;
    cmap.push_back(l.style.color);
    cmap.push_back(band);
  }
  return draw_figure(out_dir / stem, opt.formats, opt.width, opt.height, cmap, [&](PlplotFigure& out) {
    Frame f = frame;
    plstream& pls = out.pls();
    const double scale = out.char_scale(out.text_px()), lw = out.line_scale();
    pls.schr(0.0, scale);
    pls.vpor(kComparisonViewport[0], kComparisonViewport[1], kComparisonViewport[2], kComparisonViewport[3]);

    // Legend: the place that hides the fewest data; when every place hides some, the
    // y range grows to leave the top free.
    const std::vector<LegendEntry> entries = legend_entries(fig.lines, lw);
    const bool beside = entries.size() > kLegendInsideMax;
    LegendBox box = beside ? make_room_for_legend(out, entries, 0.9 * scale)
                           : place_legend(out, entries, 0.9 * scale, legend_samples(fig.lines, f));
    if (!beside && box.covered > 0) {
      const LegendBox flat = flattest_legend(out, entries, 0.9 * scale);
      if (flat.height < 0.6) {
        f.y1 = f.y0 + (f.y1 - f.y0) / (1.0 - flat.height - 0.05);
        box = place_legend(out, entries, 0.9 * scale, legend_samples(fig.lines, f));
      }
    }

    pls.wind(f.x0, f.x1, f.y0, f.y1);
    pls.col0(kGridGrey);
    pls.width(0.6 * lw);
    const bool numeric = fig.x.numeric;
    pls.box(numeric ? (xlog ? "gl" : "g") : "g", numeric ? 0.0 : 1.0, 0, f.ylog ? "gl" : "g", 0.0, 0);
    pls.width(1.0 * lw);
    draw_bands(pls, fig.lines, f, lw);
    draw_means(pls, fig.lines, entries, f);
    const bool too_few = mark_too_few(pls, fig.lines, entries, f, scale);
    const bool y_own = draw_frame(out, fig, f, lw);
    draw_legend(out, entries, box, 0.9 * scale, kLegendBg, kGrey);
    draw_titles_of(out, fig, f, scale, y_own, too_few);
  });
}

// The fewest and most trials behind the lines' points (-1 when summary.csv has no trials).
std::pair<std::int64_t, std::int64_t> trials_range(const std::vector<Line>& lines, const std::vector<Row>& rows) {
  std::int64_t lo = -1, hi = -1;
  for (const Line& l : lines)
    for (std::size_t r : l.rows) {
      const std::int64_t n = rows[r].trials;
      if (n < 0) continue;
      lo = lo < 0 ? n : std::min(lo, n);
      hi = std::max(hi, n);
    }
  return {lo, hi};
}

}  // namespace

std::map<std::string, std::string> axis_units_of(const Manifest& manifest) {
  std::map<std::string, std::string> units;
  for (const auto& [axis, unit] : manifest.axis_units)
    if (!unit.empty()) units[axis] = unit;
  return units;
}

namespace {

// The metrics a figure may draw, as the manifest defines them (its metrics and its
// uncensored properties); none when it defines none (summary.csv's columns then).
std::vector<std::string> defined_metrics(const Manifest& manifest) {
  std::vector<std::string> valid;
  if (manifest.metrics.empty()) return valid;
  for (const auto& [name, info] : manifest.metrics) valid.push_back(name);
  for (const auto& [name, info] : manifest.properties)
    if (info.censored_by.empty()) valid.push_back(name);
  return valid;
}

// What every figure of one summary shares.
struct SummaryFigures {
  const CsvTable& t;
  const std::vector<Row>& rows;
  const std::vector<std::string>& axes;
  const std::vector<MetricColumns>& metrics;
  bool several_variants;
  const std::map<std::string, std::string>& axis_units;
  const std::string& experiment;
  const TrialValues* values;
};

// The figures of one variant: each axis with two values or more, against each metric.
void draw_variant(const SummaryFigures& s, const std::string& variant, const ComparisonOptions& opt,
                  const fs::path& out_dir, std::vector<fs::path>& written) {
  std::vector<const Row*> vrows;
  for (const auto& r : s.rows)
    if (r.variant == variant) vrows.push_back(&r);
  const std::vector<bool> varies = varying_axes(vrows, s.axes);
  for (std::size_t a = 0; a < s.axes.size(); ++a) {
    if (!opt.axes.empty() && std::find(opt.axes.begin(), opt.axes.end(), s.axes[a]) == opt.axes.end()) continue;
    const AxisLines al = lines_of(s.t, s.rows, vrows, s.axes, a, varies, variant);
    if (al.xvals.size() < 2) continue;
    const XAxis x = x_axis_of(al.xvals);
    const auto [trials_min, trials_max] = trials_range(al.lines, s.rows);
    for (const MetricColumns& m : s.metrics) {
      Figure fig{s.t,        s.rows,       al.lines,     x,       s.axes[a], m, variant, s.several_variants, trials_min,
                 trials_max, s.axis_units, s.experiment, s.values};
      const auto files = draw_comparison(fig, a, opt, out_dir);
      written.insert(written.end(), files.begin(), files.end());
    }
  }
}

// The per-trial values of the metrics trials.csv has (and marks those metrics), for
// bootstrap intervals; none when the folder lists no trials.csv.
std::optional<TrialValues> per_trial_values(const fs::path& dir, const Manifest& manifest,
                                            std::vector<MetricColumns>& metrics) {
  std::vector<std::string> names;
  for (const MetricColumns& m : metrics) names.push_back(m.name);
  std::vector<bool> found;
  std::optional<TrialValues> values = read_listed_trial_values(dir, manifest, names, found);
  for (std::size_t k = 0; k < metrics.size(); ++k) metrics[k].per_trial = found[k];
  return values;
}

}  // namespace

std::vector<fs::path> render_comparisons(const fs::path& results_dir, const Manifest& manifest,
                                         const ComparisonOptions& opt, const fs::path& out_dir) {
  check_options(opt);
  const std::vector<std::string> defined = defined_metrics(manifest);
  if (!defined.empty()) check_metrics(opt, defined);  // before the summary is read
  const CsvTable t = CsvTable::read(results_dir / layout::file_of(layout::Export::summary), "summary");
  if (defined.empty()) check_metrics(opt, metrics_in_header(t));
  const std::vector<std::string> axes = axes_of(manifest, t, opt);
  std::vector<MetricColumns> metrics = metric_columns_of(t, opt, manifest);
  std::vector<Row> rows;
  std::vector<std::string> variants;
  read_rows(t, manifest, axes, metrics, rows, variants);
  const std::map<std::string, std::string> axis_units = axis_units_of(manifest);
  const std::optional<TrialValues> values = per_trial_values(results_dir, manifest, metrics);
  const SummaryFigures figures{
      t, rows, axes, metrics, variants.size() > 1, axis_units, manifest.experiment, values ? &*values : nullptr};
  std::vector<fs::path> written;
  for (const std::string& variant : variants) draw_variant(figures, variant, opt, out_dir, written);
  return written;
}

}  // namespace poltrack::render
