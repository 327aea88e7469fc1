#include "render/ecdf.hpp"
#include "framework/core/error.hpp"
#include "framework/format/columns.hpp"
#include "framework/format/file_names.hpp"
#include "framework/format/names.hpp"
#include "framework/format/results_layout.hpp"

#include <fmt/format.h>
#include <plstream.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

#include "render/comparison.hpp"
#include "render/csv_table.hpp"
#include "render/labels.hpp"
#include "render/plplot_figure.hpp"
#include "render/strategy_style.hpp"

namespace poltrack::render {
namespace fs = std::filesystem;

namespace {

// Curve i (in the order styles_of gives) is drawn in cmap0 entry kLine0 + i.
enum : int { kWhite = 0, kBlack = 1, kGrey = 2, kGridGrey = 3, kLegendBg = 4, kLine0 = 5 };

struct Curve {
  std::string variant, label, name;
  bool oracle = false;
  std::int64_t point = 0;
  double threshold = 0;
  std::int64_t events = -1;
  bool empty_periods = false;                                // the one row without periods
  std::vector<std::pair<std::int64_t, std::int64_t>> steps;  // (n, recovered), n ascending
  std::size_t first_row = 0;
  std::vector<std::string> axes;  // axis cells of its first row
  double final_fraction() const {
    return events > 0 && !steps.empty() ? static_cast<double>(steps.back().second) / events : 0.0;
  }
};

bool same_threshold(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); }

// The columns of recovery.csv.
struct Columns {
  std::size_t variant, point, label, name, oracle, threshold, periods, recovered, events;
  explicit Columns(const CsvTable& t)
      : variant(t.column(columns::variant)),
        point(t.column(columns::point)),
        label(t.column(columns::strategy)),
        name(t.column(columns::strategy_name)),
        oracle(t.column(columns::oracle)),
        threshold(t.column(columns::threshold)),
        periods(t.column(columns::periods)),
        recovered(t.column(columns::recovered)),
        events(t.column(columns::events)) {}
};

// One row of recovery.csv, checked on its own.
struct Row {
  std::string variant, label, oracle;
  std::int64_t point = 0, recovered = 0, events = 0, n = -1;
  double threshold = 0;
  bool no_periods = false;
};

Row read_row(const CsvTable& t, const Columns& c, std::size_t r) {
  Row w;
  w.variant = t.cell(r, c.variant);
  if (w.variant.empty()) t.fail(r, "empty variant");
  w.point = t.integer(r, c.point);
  if (w.point < 0) t.fail(r, fmt::format("column 'point': {} is negative", w.point));
  w.label = t.cell(r, c.label);
  if (w.label.empty()) t.fail(r, "empty strategy label");
  w.oracle = t.cell(r, c.oracle);
  if (w.oracle != "0" && w.oracle != "1") t.fail(r, fmt::format("column 'oracle': '{}' is not 0 or 1", w.oracle));
  w.threshold = t.number(r, c.threshold);
  if (!(w.threshold > 0) || !std::isfinite(w.threshold))
    t.fail(r, fmt::format("column 'threshold': {} is not a positive number", t.cell(r, c.threshold)));
  w.recovered = t.integer(r, c.recovered);
  w.events = t.integer(r, c.events);
  if (w.recovered < 0) t.fail(r, fmt::format("column 'recovered': {} is negative", w.recovered));
  if (w.events < 0) t.fail(r, fmt::format("column 'events': {} is negative", w.events));
  if (w.recovered > w.events) t.fail(r, fmt::format("recovered {} > events {}", w.recovered, w.events));
  w.no_periods = t.cell(r, c.periods).empty();
  if (!w.no_periods) {
    w.n = t.integer(r, c.periods);
    if (w.n < 0) t.fail(r, fmt::format("column 'periods': {} is negative", w.n));
  } else if (w.recovered != 0) {
    t.fail(r, fmt::format("recovered {} with no periods", w.recovered));
  }
  return w;
}

// Every curve of recovery.csv, checked whole before anything is drawn.
struct CurveSet {
  std::vector<Curve> curves;
  std::map<std::int64_t, std::string> point_variant;
  std::vector<double> thresholds;  // in the file
  std::vector<std::string> axes;   // sweep-axis columns
};

// A row continues its curve: same events, ascending periods, a count that only grows.
void check_continues(const CsvTable& t, std::size_t r, const Row& w, const Curve& c) {
  if (c.events != w.events)
    t.fail(r, fmt::format("events {} differ from {} on line {} of the same strategy and threshold", w.events, c.events,
                          t.line(c.first_row)));
  if (c.empty_periods || w.no_periods)
    t.fail(r, fmt::format("a row without periods must be the only one of its strategy and threshold (see line {})",
                          t.line(c.first_row)));
  if (w.n <= c.steps.back().first)
    t.fail(r, fmt::format("periods {} not after {} (rows must be in ascending periods)", w.n, c.steps.back().first));
  if (w.recovered < c.steps.back().second)
    t.fail(r, fmt::format("the cumulative count decreases from {} to {}", c.steps.back().second, w.recovered));
}

CurveSet read_curves(const CsvTable& t) {
  const Columns col(t);
  CurveSet set;
  for (std::size_t c = col.point + 1; c < col.label; ++c) set.axes.push_back(t.header()[c]);
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const Row w = read_row(t, col, r);
    const auto [pv, inserted] = set.point_variant.emplace(w.point, w.variant);
    if (!inserted && pv->second != w.variant)
      t.fail(r,
             fmt::format("point {} is of variant '{}' on an earlier line, here '{}'", w.point, pv->second, w.variant));
    auto it = std::find_if(set.curves.begin(), set.curves.end(), [&](const Curve& c) {
      return c.point == w.point && c.label == w.label && same_threshold(c.threshold, w.threshold);
    });
    if (it == set.curves.end()) {
      Curve c;
      c.variant = w.variant;
      c.label = w.label;
      c.name = t.cell(r, col.name);
      c.oracle = w.oracle == "1";
      c.point = w.point;
      c.threshold = w.threshold;
      c.events = w.events;
      c.first_row = r;
      for (std::size_t k = col.point + 1; k < col.label; ++k) c.axes.push_back(t.cell(r, k));
      set.curves.push_back(std::move(c));
      it = set.curves.end() - 1;
    } else {
      check_continues(t, r, w, *it);
    }
    if (w.no_periods)
      it->empty_periods = true;
    else
      it->steps.emplace_back(w.n, w.recovered);
    if (std::none_of(set.thresholds.begin(), set.thresholds.end(),
                     [&](double x) { return same_threshold(x, w.threshold); }))
      set.thresholds.push_back(w.threshold);
  }
  return set;
}

double log_periods(std::int64_t n) { return std::log10(static_cast<double>(std::max<std::int64_t>(n, 1))); }

// The staircase of a curve in world coordinates (x = log10 periods, up to lx1).
void staircase(const Curve& c, double lx1, std::vector<PLFLT>& x, std::vector<PLFLT>& y) {
  const double ev = static_cast<double>(c.events);
  double f = 0.0;
  std::size_t i = 0;
  for (; i < c.steps.size() && c.steps[i].first <= 1; ++i) f = c.steps[i].second / ev;
  x = {0.0};
  y = {f};
  for (; i < c.steps.size(); ++i) {
    x.push_back(log_periods(c.steps[i].first));
    y.push_back(f);
    f = c.steps[i].second / ev;
    x.push_back(log_periods(c.steps[i].first));
    y.push_back(f);
  }
  x.push_back(lx1);
  y.push_back(f);
}

struct Style {
  const Curve* c;
  LegendEntry e;
  PlColor color;
};

// Legend entries and curve styles (strategy_style.hpp), the reference first: drawn
// first, under the others, so a curve that follows it stays in sight.
std::vector<Style> styles_of(const std::vector<const Curve*>& cs, const Curve* ref, double lw) {
  std::vector<Style> styles;
  std::vector<const Curve*> order;
  if (ref) order.push_back(ref);
  for (const Curve* c : cs)
    if (c != ref) order.push_back(c);
  for (const Curve* c : order) {
    const StrategyStyle st = strategy_style(c->label, c->oracle);
    LegendEntry e;
    e.text = c == ref ? c->label + (c->label == "oracle" ? " (reference)" : " (oracle, reference)")
                      : strategy_legend(c->label, c->oracle);
    e.line_color = kLine0 + static_cast<int>(styles.size());
    e.line_style = st.line_style;
    e.line_width = 2.0 * lw * st.width;
    e.symbol = st.marker;
    styles.push_back({c, e, st.color});
  }
  return styles;
}

// Points along every curve in viewport fractions, for the legend to avoid.
std::vector<std::pair<double, double>> curve_samples(const std::vector<Style>& styles, double lx1, double wx0,
                                                     double wx1) {
  std::vector<std::pair<double, double>> samples;
  for (const auto& s : styles) {
    std::vector<PLFLT> x, y;
    staircase(*s.c, lx1, x, y);
    for (std::size_t i = 0; i + 1 < x.size(); ++i)
      for (double u = 0; u <= 1.0; u += 0.05)
        samples.emplace_back((x[i] + u * (x[i + 1] - x[i]) - wx0) / (wx1 - wx0),
                             (y[i] + u * (y[i + 1] - y[i]) - kEcdfYRange[0]) / (kEcdfYRange[1] - kEcdfYRange[0]));
  }
  return samples;
}

void draw_curves(plstream& pls, const std::vector<Style>& styles, double lx1, double scale) {
  for (const auto& s : styles) {
    std::vector<PLFLT> x, y;
    staircase(*s.c, lx1, x, y);
    pls.col0(s.e.line_color);
    pls.width(s.e.line_width);
    pls.lsty(s.e.line_style);
    pls.line(static_cast<PLINT>(x.size()), x.data(), y.data());
    pls.lsty(1);
    PLFLT mx[1] = {x.back()}, my[1] = {y.back()};
    pls.schr(0.0, scale * 1.1);
    pls.string(1, mx, my, s.e.symbol.c_str());
    pls.schr(0.0, scale);
  }
}

// The point's own axis values (a strategy's swept parameters are not the point's), as
// its traces' folder names them (format/file_names.hpp).
std::vector<AxisText> point_axes(const std::vector<const Curve*>& cs, const std::vector<std::string>& axes,
                                 const Manifest& manifest) {
  const ManifestStrategy* front = manifest.strategy(cs.front()->point, cs.front()->label);
  const std::map<std::string, std::string> axis_units = axis_units_of(manifest);
  std::vector<AxisText> out;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    const std::string& v = cs.front()->axes[a];
    if (v.empty() || (front && front->sweeps(axes[a]))) continue;
    const auto u = axis_units.find(axes[a]);
    out.push_back({axes[a], v, u != axis_units.end() ? u->second : ""});
  }
  return out;
}

// The subtitle lines: the point with its axis values, the number of target changes.
std::vector<std::string> title_parts(std::int64_t point, const std::string& variant,
                                     const std::vector<const Curve*>& cs, const Curve* ref,
                                     const std::vector<AxisText>& axes, const char* plural) {
  std::int64_t ev_min = -1, ev_max = -1;
  for (const Curve* c : cs) {
    ev_min = ev_min < 0 ? c->events : std::min(ev_min, c->events);
    ev_max = std::max(ev_max, c->events);
  }
  std::vector<std::string> where;
  for (const AxisText& a : axes)
    where.push_back(a.name + " = " + rounded_text(a.value) + (a.unit.empty() || a.unit == "1" ? "" : " " + a.unit));
  std::vector<std::string> parts{fmt::format("point {} ({})", point, variant)};
  for (std::size_t i = 0; i < where.size(); ++i) parts[0] += (i == 0 ? ": " : ", ") + where[i];
  parts.push_back(ev_min == ev_max ? fmt::format("{} {}", ev_min, plural)
                                   : fmt::format("{}–{} {}", ev_min, ev_max, plural));
  if (!ref) parts.push_back("no oracle strategy in this run");
  return parts;
}

// What a figure's recoveries are timed from: its file, names and axis words.
struct EventWords {
  std::string_view csv;
  const char* tag;     // in the figure's file name
  const char* plural;  // "target changes"
  const char* x_label;
};
const EventWords& words_of(const EcdfOptions& opt) {
  static const EventWords change{layout::file_of(layout::Export::recovery), "recover", "target changes",
                                 "periods after the target change"};
  static const EventWords transient{layout::file_of(layout::Export::transient_recovery), "transient", "transients",
                                    "periods from the transient's first disturbed period"};
  return opt.transients ? transient : change;
}

// One figure: the curves `cs` of a point and threshold.
std::vector<fs::path> draw_ecdf(std::int64_t point, const std::string& variant, double th,
                                const std::vector<const Curve*>& cs, const CurveSet& set, const Manifest& manifest,
                                const EcdfOptions& opt, const fs::path& out_dir) {
  const std::vector<AxisText> axes = point_axes(cs, set.axes, manifest);
  const Curve* ref = nullptr;
  for (const Curve* c : cs)
    if (c->name == "oracle") {
      ref = c;
      break;
    }
  std::int64_t nmax = 10;
  for (const Curve* c : cs)
    if (!c->steps.empty()) nmax = std::max(nmax, c->steps.back().first);
  const double lx1 = std::log10(static_cast<double>(nmax));
  const double wx0 = 0.0, wx1 = (1.0 + kEcdfXMargin) * lx1;

  const EventWords& w = words_of(opt);
  const fs::path stem =
      out_dir / fmt::format("ecdf-{}-{}{}", point_file_name(point, variant, axes), w.tag, threshold_tag(th));
  fs::create_directories(out_dir);
  std::vector<PlColor> cmap{{255, 255, 255}, {0, 0, 0}, {110, 110, 110}, {215, 215, 215}, {255, 255, 255, 0.85}};
  const std::vector<Style> styles = styles_of(cs, ref, 1.0);
  for (const Style& st : styles) cmap.push_back(st.color);
  return draw_figure(stem, opt.formats, opt.width, opt.height, cmap, [&](PlplotFigure& out) {
    plstream& pls = out.pls();
    const double scale = out.char_scale(out.text_px()), lw = out.line_scale();
    pls.schr(0.0, scale);
    pls.vpor(kEcdfViewport[0], kEcdfViewport[1], kEcdfViewport[2], kEcdfViewport[3]);
    pls.wind(wx0, wx1, kEcdfYRange[0], kEcdfYRange[1]);

    std::vector<Style> drawn = styles;
    std::vector<LegendEntry> entries;
    for (auto& st : drawn) {
      st.e.line_width *= lw;
      entries.push_back(st.e);
    }
    const LegendBox box = entries.size() > kLegendInsideMax
                              ? make_room_for_legend(out, entries, 0.9 * scale)
                              : place_legend(out, entries, 0.9 * scale, curve_samples(drawn, lx1, wx0, wx1));
    pls.wind(wx0, wx1, kEcdfYRange[0], kEcdfYRange[1]);  // again, for a viewport the legend narrowed

    pls.col0(kGridGrey);
    pls.width(0.6 * lw);
    pls.box("gl", 0.0, 0, "g", 0.1, 0);
    pls.width(1.0 * lw);
    draw_curves(pls, drawn, lx1, scale);
    pls.width(1.0 * lw);
    pls.col0(kBlack);
    pls.box(label_short_log_axis(out, 'x', wx0, wx1) ? "bcstl" : "bcnstl", 0.0, 0, "bcnstv", 0.2, 2);
    draw_legend(out, entries, box, 0.9 * scale, kLegendBg, kGrey);

    pls.col0(kBlack);
    pls.mtex("b", 3.4, 0.5, 0.5, w.x_label);
    pls.mtex("l", 4.6, 0.5, 0.5, fmt::format("fraction of {} recovered", w.plural).c_str());
    draw_titles(out, scale,
                fmt::format("{}Recovery after {}: chord < {}",
                            manifest.experiment.empty() ? "" : manifest.experiment + ": ", w.plural, rounded(th)),
                title_parts(point, variant, cs, ref, axes, w.plural));
  });
}

void check_options(const EcdfOptions& opt) {
  if (opt.width < 200 || opt.height < 200 || opt.width > 20000 || opt.height > 20000)
    throw Error(ErrorCategory::bad_input,
                fmt::format("ECDF figure size {}x{} out of range (200 .. 20000 px)", opt.width, opt.height));
  for (double th : opt.thresholds)
    if (!(th > 0) || !std::isfinite(th))
      throw Error(ErrorCategory::bad_input, fmt::format("recovery threshold {} is not a positive number", th));
}

// The thresholds asked for, each one recovery.csv holds; by default the run's first.
std::vector<double> thresholds_to_draw(const EcdfOptions& opt, const CurveSet& set, const CsvTable& t) {
  if (opt.thresholds.empty()) return {set.thresholds.front()};
  for (double th : opt.thresholds)
    if (std::none_of(set.thresholds.begin(), set.thresholds.end(), [&](double x) { return same_threshold(x, th); })) {
      std::string list;
      for (double x : set.thresholds) list += (list.empty() ? "" : ", ") + fmt::format("{}", x);
      throw Error(ErrorCategory::bad_input,
                  fmt::format("{}: no recovery threshold {}; it has {}", t.path().string(), th, list));
    }
  return opt.thresholds;
}

}  // namespace

std::vector<fs::path> render_ecdfs(const fs::path& results_dir, const Manifest& manifest, const EcdfOptions& opt,
                                   const fs::path& out_dir) {
  check_options(opt);
  const CsvTable t = CsvTable::read(results_dir / words_of(opt).csv, "recovery table");
  const CurveSet set = read_curves(t);
  if (set.curves.empty()) return {};
  const std::vector<double> thresholds = thresholds_to_draw(opt, set, t);
  std::vector<fs::path> written;
  for (const auto& [point, variant] : set.point_variant)
    for (double th : thresholds) {
      std::vector<const Curve*> cs;
      for (const Curve& c : set.curves)
        if (c.point == point && same_threshold(c.threshold, th) && c.events > 0) cs.push_back(&c);
      if (cs.empty()) continue;  // no target changes at this point
      const auto files = draw_ecdf(point, variant, th, cs, set, manifest, opt, out_dir);
      written.insert(written.end(), files.begin(), files.end());
    }
  return written;
}

}  // namespace poltrack::render
