#include "comparison.hpp"
#include "framework/core/error.hpp"

#include <fmt/format.h>
#include <plstream.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include "csv_table.hpp"
#include "plplot_png.hpp"

namespace poltrack::render {
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// cmap0 layout of the comparison figures.
enum : int {
  kWhite = 0,
  kBlack = 1,
  kGrey = 2,
  kGridGrey = 3,
  kLegendBg = 4,
  kLine0 = 5,
  kBand0 = kLine0 + kPaletteSize
};
const char* const kSymbols[] = {"●", "■", "▲", "◆", "▼", "⬟"};

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

struct MetricColumns {
  std::string name, unit, definition;
  std::size_t mean = 0, lo = 0, hi = 0;
};

struct Row {
  std::size_t index = 0;  // in the table
  std::string variant, label;
  bool oracle = false;
  std::int64_t trials = -1;
  std::vector<std::string> axes;
};

struct Point {
  double x = 0, mean = kNaN, lo = kNaN, hi = kNaN;
};

struct Line {
  std::string key, legend;
  std::vector<std::size_t> rows;  // rows of the summary, one per x
  std::vector<Point> points;      // sorted by x
};

std::string metric_list(const std::vector<std::string>& names) { return join(names, ", "); }

// Metric names with summary columns M_mean, M_ci95_lo, M_ci95_hi.
std::vector<std::string> metrics_in_header(const CsvTable& t) {
  std::vector<std::string> out;
  for (const auto& h : t.header())
    if (h.size() > 5 && h.compare(h.size() - 5, 5, "_mean") == 0) {
      const std::string m = h.substr(0, h.size() - 5);
      if (t.find(m + "_ci95_lo") && t.find(m + "_ci95_hi")) out.push_back(m);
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
};

}  // namespace

// The "[param=value]" tag the strategy axis `axis` put into `label` (labels of a
// strategy swept over its parameter `param` are "BASE[param=value]..." and the axis is
// "BASE.param"), or nullopt when the axis is not one of this strategy's.
std::optional<std::string> strategy_axis_tag(const std::string& label, const std::string& axis,
                                             const std::string& value) {
  if (value.empty()) return std::nullopt;
  for (std::size_t dot = axis.find('.'); dot != std::string::npos; dot = axis.find('.', dot + 1)) {
    const std::string base = axis.substr(0, dot);
    const std::string tag = "[" + axis.substr(dot + 1) + "=" + value + "]";
    if (label.size() > base.size() && label.compare(0, base.size(), base) == 0 && label[base.size()] == '[' &&
        label.find(tag, base.size()) != std::string::npos)
      return tag;
  }
  return std::nullopt;
}

std::vector<fs::path> render_comparisons(const fs::path& results_dir, const nlohmann::json& manifest,
                                         const ComparisonOptions& opt, const fs::path& out_dir) {
  if (opt.width < 200 || opt.height < 200 || opt.width > 20000 || opt.height > 20000)
    throw Error(ErrorCategory::bad_input,
                fmt::format("comparison figure size {}x{} out of range (200 .. 20000 px)", opt.width, opt.height));
  if (opt.metrics.empty()) throw Error(ErrorCategory::bad_input, "no metric asked for the comparison figures");

  // Valid metrics: the manifest's definitions (else the summary's columns).
  const nlohmann::json* defs = nullptr;
  if (manifest.is_object() && manifest.contains("metrics") && manifest["metrics"].is_object() &&
      !manifest["metrics"].empty())
    defs = &manifest["metrics"];
  auto check_metrics = [&](const std::vector<std::string>& valid) {
    for (const auto& m : opt.metrics)
      if (std::find(valid.begin(), valid.end(), m) == valid.end())
        throw Error(ErrorCategory::bad_input, fmt::format("unknown metric '{}'; valid: {}", m, metric_list(valid)));
  };
  if (defs) {
    std::vector<std::string> valid;
    for (const auto& [k, v] : defs->items()) valid.push_back(k);
    check_metrics(valid);
  }

  const CsvTable t = CsvTable::read(results_dir / "summary.csv", "summary");
  if (!defs) check_metrics(metrics_in_header(t));

  // Axis columns: the manifest's config.axes, else those between "point" and "strategy".
  std::vector<std::string> axes;
  if (manifest.is_object() && manifest.contains("config") && manifest["config"].is_object() &&
      manifest["config"].contains("axes") && manifest["config"]["axes"].is_array()) {
    for (const auto& a : manifest["config"]["axes"])
      if (a.is_string()) axes.push_back(a.get<std::string>());
  } else {
    const std::size_t p = t.column("point"), s = t.column("strategy");
    for (std::size_t c = p + 1; c < s; ++c) axes.push_back(t.header()[c]);
  }
  for (const auto& a : opt.axes)
    if (std::find(axes.begin(), axes.end(), a) == axes.end())
      throw Error(ErrorCategory::bad_input, fmt::format("unknown sweep axis '{}'; axes of this run: {}", a,
                                                        axes.empty() ? "none" : join(axes, ", ")));
  std::vector<std::size_t> axis_col;
  for (const auto& a : axes) axis_col.push_back(t.column(a));
  const std::size_t c_variant = t.column("variant"), c_point = t.column("point"), c_label = t.column("strategy"),
                    c_oracle = t.column("oracle");
  const std::optional<std::size_t> c_trials = t.find("trials");

  std::vector<MetricColumns> metrics;
  for (const auto& m : opt.metrics) {
    MetricColumns mc{m, "", "", t.column(m + "_mean"), t.column(m + "_ci95_lo"), t.column(m + "_ci95_hi")};
    if (defs && defs->contains(m) && (*defs)[m].is_object()) {
      const auto& d = (*defs)[m];
      if (d.contains("unit") && d["unit"].is_string()) mc.unit = d["unit"].get<std::string>();
      if (d.contains("definition") && d["definition"].is_string()) mc.definition = d["definition"].get<std::string>();
    }
    metrics.push_back(mc);
  }

  // Rows, checked whole before anything is drawn.
  std::vector<Row> rows;
  std::vector<std::string> variants;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    Row row;
    row.index = r;
    row.variant = t.cell(r, c_variant);
    if (row.variant.empty()) t.fail(r, "empty variant");
    t.integer(r, c_point);
    row.label = t.cell(r, c_label);
    if (row.label.empty()) t.fail(r, "empty strategy label");
    const std::string& o = t.cell(r, c_oracle);
    if (o != "0" && o != "1") t.fail(r, fmt::format("column 'oracle': '{}' is not 0 or 1", o));
    row.oracle = o == "1";
    if (c_trials) row.trials = t.integer(r, *c_trials);
    for (std::size_t c : axis_col) row.axes.push_back(t.cell(r, c));
    for (const auto& m : metrics) {
      t.number(r, m.mean);
      t.number(r, m.lo);
      t.number(r, m.hi);
    }
    if (std::find(variants.begin(), variants.end(), row.variant) == variants.end()) variants.push_back(row.variant);
    rows.push_back(std::move(row));
  }

  std::map<std::string, std::string> axis_units;
  if (manifest.is_object() && manifest.contains("axis_units") && manifest["axis_units"].is_object())
    for (const auto& [k, v] : manifest["axis_units"].items())
      if (v.is_string() && !v.get<std::string>().empty()) axis_units[k] = v.get<std::string>();

  std::vector<fs::path> written;
  for (const std::string& variant : variants) {
    std::vector<const Row*> vrows;
    for (const auto& r : rows)
      if (r.variant == variant) vrows.push_back(&r);
    // Scenario-axis values that vary in the variant (they split the lines).
    std::vector<bool> varies(axes.size(), false);
    for (std::size_t b = 0; b < axes.size(); ++b) {
      std::set<std::string> vals;
      for (const Row* r : vrows)
        if (!r->axes[b].empty() && !strategy_axis_tag(r->label, axes[b], r->axes[b])) vals.insert(r->axes[b]);
      varies[b] = vals.size() >= 2;
    }

    for (std::size_t a = 0; a < axes.size(); ++a) {
      if (!opt.axes.empty() && std::find(opt.axes.begin(), opt.axes.end(), axes[a]) == opt.axes.end()) continue;
      // The axis's values in sweep order, and the lines.
      std::vector<std::string> xvals;
      std::vector<Line> lines;
      for (const Row* r : vrows) {
        const std::string& v = r->axes[a];
        if (v.empty()) continue;
        if (std::find(xvals.begin(), xvals.end(), v) == xvals.end()) xvals.push_back(v);
        std::string label = r->label;
        if (const auto tag = strategy_axis_tag(label, axes[a], v)) label.erase(label.find(*tag), tag->size());
        std::vector<std::string> others;
        std::string key = label;
        for (std::size_t b = 0; b < axes.size(); ++b) {
          if (b == a || r->axes[b].empty() || strategy_axis_tag(r->label, axes[b], r->axes[b])) continue;
          key += "\x1f" + axes[b] + "=" + r->axes[b];
          if (varies[b]) others.push_back(axes[b] + "=" + r->axes[b]);
        }
        auto it = std::find_if(lines.begin(), lines.end(), [&](const Line& l) { return l.key == key; });
        if (it == lines.end()) {
          Line l;
          l.key = key;
          l.legend = label + (others.empty() ? "" : ", " + join(others, ", "));
          if (r->oracle && label.find("[oracle]") == std::string::npos && label != "oracle") l.legend += " (oracle)";
          lines.push_back(std::move(l));
          it = lines.end() - 1;
        }
        for (std::size_t prev : it->rows)
          if (rows[prev].axes[a] == v)
            t.fail(r->index, fmt::format("a second row of '{}' at {}={} in variant '{}' (first on line {})", it->legend,
                                         axes[a], v, variant, t.line(prev)));
        it->rows.push_back(r->index);
      }
      if (xvals.size() < 2) continue;

      // Numeric axis, or categories in sweep order.
      std::vector<double> xnum;
      bool numeric = true;
      for (const auto& v : xvals) {
        const auto x = parse_number(v);
        if (!x || !std::isfinite(*x)) {
          numeric = false;
          break;
        }
        xnum.push_back(*x);
      }
      auto x_of = [&](const std::string& v) -> double {
        const std::size_t i = static_cast<std::size_t>(std::find(xvals.begin(), xvals.end(), v) - xvals.begin());
        return numeric ? xnum[i] : static_cast<double>(i);
      };
      const double xmin = numeric ? *std::min_element(xnum.begin(), xnum.end()) : 0.0;
      const double xmax = numeric ? *std::max_element(xnum.begin(), xnum.end()) : xvals.size() - 1.0;
      std::int64_t trials_min = -1, trials_max = -1;
      for (const Line& l : lines)
        for (std::size_t r : l.rows) {
          const std::int64_t n = rows[r].trials;
          if (n < 0) continue;
          trials_min = trials_min < 0 ? n : std::min(trials_min, n);
          trials_max = std::max(trials_max, n);
        }

      for (const MetricColumns& m : metrics) {
        const std::string stem = fmt::format("comparison-{}-{}-{}", variant, axes[a], m.name);
        const fs::path png = out_dir / (stem + ".png");
        bool xlog = false;
        if (numeric && opt.x_scale == AxisScale::log) {
          if (xmin <= 0)
            throw Error(
                ErrorCategory::bad_input,
                fmt::format("{}.png: a log x scale needs positive values of {} (it has {})", stem, axes[a], xmin));
          xlog = true;
        } else if (numeric && opt.x_scale == AxisScale::automatic) {
          xlog = xmin > 0 && xmax / xmin >= 10.0;
        }

        // The lines' points, sorted by x.
        std::vector<double> means, los, his;
        for (Line& l : lines) {
          l.points.clear();
          for (std::size_t r : l.rows) {
            Point p;
            p.x = x_of(rows[r].axes[a]);
            p.mean = t.number(r, m.mean);
            p.lo = t.number(r, m.lo);
            p.hi = t.number(r, m.hi);
            if (!std::isfinite(p.mean)) p.mean = kNaN;
            if (!std::isfinite(p.lo) || !std::isfinite(p.hi)) p.lo = p.hi = kNaN;
            l.points.push_back(p);
            if (std::isfinite(p.mean)) means.push_back(p.mean);
            if (std::isfinite(p.lo)) {
              los.push_back(p.lo);
              his.push_back(p.hi);
            }
          }
          std::stable_sort(l.points.begin(), l.points.end(), [](const Point& p, const Point& q) { return p.x < q.x; });
        }

        // y scale and range.
        const double mean_min = means.empty() ? kNaN : *std::min_element(means.begin(), means.end());
        const double lo_min = los.empty() ? kNaN : *std::min_element(los.begin(), los.end());
        double ylo = means.empty() ? 0.0 : mean_min,
               yhi = means.empty() ? 1.0 : *std::max_element(means.begin(), means.end());
        bool ylog = false;
        if (opt.y_scale == AxisScale::log) {
          if (means.empty() || mean_min <= 0)
            throw Error(ErrorCategory::bad_input,
                        fmt::format("{}.png: a log y scale needs positive means of {}{}", stem, m.name,
                                    means.empty() ? " (all undefined)" : fmt::format(" (it has {})", mean_min)));
          ylog = true;
        } else if (opt.y_scale == AxisScale::automatic && !means.empty() && mean_min > 0 &&
                   (los.empty() || lo_min > 0)) {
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
        auto X = [&](double x) { return xlog ? std::log10(x) : x; };
        auto Y = [&](double y) { return ylog ? std::log10(y) : y; };
        if (numeric) {
          f.x0 = pad_lo(X(xmin), X(xmax), 0.04);
          f.x1 = pad_hi(X(xmin), X(xmax), 0.04);
        } else {
          f.x0 = -0.5;
          f.x1 = xvals.size() - 0.5;
        }
        double wy0 = Y(ylo), wy1 = Y(yhi);
        if (!(wy1 > wy0)) {
          const double d = ylog ? 0.5 : std::max(std::abs(wy0) * 0.1, 1e-3);
          wy0 -= d;
          wy1 += d;
        }
        f.y0 = pad_lo(wy0, wy1, 0.06);
        f.y1 = pad_hi(wy0, wy1, 0.06);

        fs::create_directories(out_dir);
        std::vector<PlColor> cmap{{255, 255, 255}, {0, 0, 0}, {110, 110, 110}, {215, 215, 215}, {255, 255, 255, 0.85}};
        for (int i = 0; i < kPaletteSize; ++i) cmap.push_back(palette_color(i));
        for (int i = 0; i < kPaletteSize; ++i) {
          PlColor c = palette_color(i);
          c.a = kComparisonBandAlpha;
          cmap.push_back(c);
        }
        PlplotPng out(png, opt.width, opt.height, cmap);
        plstream& pls = out.pls();
        const double scale = out.char_scale(out.text_px()), lw = out.line_scale();
        pls.schr(0.0, scale);
        pls.vpor(kComparisonViewport[0], kComparisonViewport[1], kComparisonViewport[2], kComparisonViewport[3]);

        // Legend: the place that hides the fewest data; when every place hides some, the
        // y range grows to leave the top free.
        std::vector<LegendEntry> entries;
        for (std::size_t i = 0; i < lines.size(); ++i) {
          LegendEntry e;
          e.text = lines[i].legend;
          e.line_color = kLine0 + static_cast<int>(i % kPaletteSize);
          e.line_style = 1 + static_cast<int>((i / kPaletteSize) % 8);
          e.box_color = kBand0 + static_cast<int>(i % kPaletteSize);
          e.line_width = 2.0 * lw;
          e.symbol = kSymbols[i % std::size(kSymbols)];
          entries.push_back(e);
        }
        auto samples = [&](const Frame& fr) {
          std::vector<std::pair<double, double>> pts;
          for (const Line& l : lines)
            for (std::size_t i = 0; i < l.points.size(); ++i) {
              const Point& p = l.points[i];
              auto add = [&](double y) {
                if (std::isfinite(y) && (!ylog || y > 0)) pts.emplace_back(fr.fx(X(p.x)), fr.fy(Y(y)));
              };
              add(p.mean);
              add(p.lo);
              add(p.hi);
              if (i + 1 < l.points.size()) {
                const Point& q = l.points[i + 1];
                for (double s = 0.05; s < 1.0; s += 0.05) {
                  for (auto [ya, yb] : {std::pair{p.mean, q.mean}, std::pair{p.lo, q.lo}, std::pair{p.hi, q.hi}})
                    if (std::isfinite(ya) && std::isfinite(yb) && (!ylog || (ya > 0 && yb > 0)))
                      pts.emplace_back(fr.fx(X(p.x) + s * (X(q.x) - X(p.x))), fr.fy(Y(ya) + s * (Y(yb) - Y(ya))));
                }
              }
            }
          return pts;
        };
        LegendBox box = place_legend(out, entries, 0.9 * scale, samples(f));
        if (box.covered > 0) {
          const LegendBox flat = flattest_legend(out, entries, 0.9 * scale);
          if (flat.height < 0.6) {
            f.y1 = f.y0 + (f.y1 - f.y0) / (1.0 - flat.height - 0.05);
            box = place_legend(out, entries, 0.9 * scale, samples(f));
          }
        }

        pls.wind(f.x0, f.x1, f.y0, f.y1);
        const std::string xopt = numeric ? (xlog ? "bcnstl" : "bcnst") : "bct";
        const std::string yopt = ylog ? "bcnstlv" : "bcnstv";
        pls.col0(kGridGrey);
        pls.width(0.6 * lw);
        pls.box(numeric ? (xlog ? "gl" : "g") : "g", numeric ? 0.0 : 1.0, 0, ylog ? "gl" : "g", 0.0, 0);
        pls.width(1.0 * lw);

        // Bands, then lines and markers.
        for (std::size_t i = 0; i < lines.size(); ++i) {
          const auto& pts = lines[i].points;
          pls.col0(kBand0 + static_cast<int>(i % kPaletteSize));
          std::size_t s = 0;
          while (s < pts.size()) {
            if (!std::isfinite(pts[s].lo)) {
              ++s;
              continue;
            }
            std::size_t e = s;
            while (e + 1 < pts.size() && std::isfinite(pts[e + 1].lo)) ++e;
            auto ylo_w = [&](double v) { return ylog ? (v > 0 ? std::log10(v) : f.y0 - 1.0) : v; };
            if (e > s) {
              std::vector<PLFLT> px, py;
              for (std::size_t k = s; k <= e; ++k) {
                px.push_back(X(pts[k].x));
                py.push_back(std::max(ylo_w(pts[k].lo), f.y0 - 1.0));
              }
              for (std::size_t k = e + 1; k-- > s;) {
                px.push_back(X(pts[k].x));
                py.push_back(Y(pts[k].hi));
              }
              pls.fill(static_cast<PLINT>(px.size()), px.data(), py.data());
            } else {  // a lone point: an error bar
              PLFLT bx[2] = {X(pts[s].x), X(pts[s].x)}, by[2] = {std::max(ylo_w(pts[s].lo), f.y0), Y(pts[s].hi)};
              pls.col0(kLine0 + static_cast<int>(i % kPaletteSize));
              pls.width(1.0 * lw);
              pls.line(2, bx, by);
              pls.col0(kBand0 + static_cast<int>(i % kPaletteSize));
            }
            s = e + 1;
          }
        }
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
            px.push_back(X(p.x));
            py.push_back(Y(p.mean));
          }
          flush();
          pls.lsty(1);
          std::vector<PLFLT> mx, my;
          for (const Point& p : pts)
            if (std::isfinite(p.mean)) {
              mx.push_back(X(p.x));
              my.push_back(Y(p.mean));
            }
          if (!mx.empty()) pls.string(static_cast<PLINT>(mx.size()), mx.data(), my.data(), entries[i].symbol.c_str());
        }

        pls.width(1.0 * lw);
        pls.col0(kBlack);
        const bool x_own = xlog && label_short_log_axis(out, 'x', f.x0, f.x1);
        const bool y_own = ylog && label_short_log_axis(out, 'y', f.y0, f.y1);
        std::string xopt_n = xopt, yopt_n = yopt;
        if (x_own) xopt_n.erase(xopt_n.find('n'), 1);
        if (y_own) yopt_n.erase(yopt_n.find('n'), 1);
        pls.box(xopt_n.c_str(), numeric ? 0.0 : 1.0, numeric ? 0 : 1, yopt_n.c_str(), 0.0, 0);
        if (!numeric)
          for (std::size_t i = 0; i < xvals.size(); ++i)
            pls.mtex("b", 1.6, (i + 0.5) / xvals.size(), 0.5, pl_text(xvals[i]).c_str());
        draw_legend(out, entries, box, 0.9 * scale, kLegendBg, kGrey);

        // Labels and title.
        pls.col0(kBlack);
        const auto unit_it = axis_units.find(axes[a]);
        const std::string xlabel = axes[a] + (unit_it != axis_units.end() ? " (" + unit_it->second + ")" : "");
        const std::string ylabel = m.name + (m.unit.empty() || m.unit == "1" ? "" : " (" + m.unit + ")");
        pls.mtex("b", 3.4, 0.5, 0.5, pl_text(xlabel).c_str());
        pls.mtex("l", ylog && !y_own ? 4.2 : 5.2, 0.5, 0.5, pl_text(ylabel).c_str());
        const std::string title = fmt::format(
            "{} vs {}{}", m.name, axes[a], variants.size() > 1 || variant != "default" ? " — variant " + variant : "");
        std::string trials_text;
        if (trials_min >= 0)
          trials_text = trials_min == trials_max ? fmt::format(" of {} trials", trials_min)
                                                 : fmt::format(" of {}–{} trials", trials_min, trials_max);
        draw_titles(out, scale, title,
                    {m.definition.empty() ? m.name : m.definition,
                     fmt::format("line: mean, band: 95% CI of the mean{}", trials_text)});
        out.commit();
        written.push_back(png);
      }
    }
  }
  return written;
}

}  // namespace poltrack::render
