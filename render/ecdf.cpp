#include "ecdf.hpp"
#include "framework/core/error.hpp"

#include <fmt/format.h>
#include <plstream.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

#include "comparison.hpp"
#include "csv_table.hpp"
#include "plplot_png.hpp"

namespace poltrack::render {
namespace fs = std::filesystem;

namespace {

enum : int { kWhite = 0, kBlack = 1, kGrey = 2, kGridGrey = 3, kLegendBg = 4, kLine0 = 5 };
const char* const kSymbols[] = {"●", "■", "▲", "◆", "▼", "⬟"};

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

std::string threshold_tag(double t) {
  std::string s = fmt::format("{}", t);
  for (char& c : s) {
    if (c == '.') c = 'p';
    if (c == '-') c = 'm';
    if (c == '+') c = 'p';
  }
  return s;
}

}  // namespace

std::vector<fs::path> render_ecdfs(const fs::path& results_dir, const nlohmann::json& manifest, const EcdfOptions& opt,
                                   const fs::path& out_dir) {
  if (opt.width < 200 || opt.height < 200 || opt.width > 20000 || opt.height > 20000)
    throw Error(ErrorCategory::bad_input,
                fmt::format("ECDF figure size {}x{} out of range (200 .. 20000 px)", opt.width, opt.height));
  if (opt.thresholds.empty()) throw Error(ErrorCategory::bad_input, "no recovery threshold asked for the ECDF figures");
  for (double th : opt.thresholds)
    if (!(th > 0) || !std::isfinite(th))
      throw Error(ErrorCategory::bad_input, fmt::format("recovery threshold {} is not a positive number", th));

  const CsvTable t = CsvTable::read(results_dir / "recovery.csv", "recovery table");
  const std::size_t c_variant = t.column("variant"), c_point = t.column("point"), c_label = t.column("strategy"),
                    c_name = t.column("strategy_name"), c_oracle = t.column("oracle"),
                    c_threshold = t.column("threshold"), c_periods = t.column("periods"),
                    c_recovered = t.column("recovered"), c_events = t.column("events");
  std::vector<std::string> axes;
  for (std::size_t c = c_point + 1; c < c_label; ++c) axes.push_back(t.header()[c]);

  // Curves, checked whole before anything is drawn.
  std::vector<Curve> curves;
  std::map<std::int64_t, std::string> point_variant;
  std::vector<double> thresholds_in_file;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const std::string& variant = t.cell(r, c_variant);
    if (variant.empty()) t.fail(r, "empty variant");
    const std::int64_t point = t.integer(r, c_point);
    if (point < 0) t.fail(r, fmt::format("column 'point': {} is negative", point));
    const auto [pv, inserted] = point_variant.emplace(point, variant);
    if (!inserted && pv->second != variant)
      t.fail(r, fmt::format("point {} is of variant '{}' on an earlier line, here '{}'", point, pv->second, variant));
    const std::string& label = t.cell(r, c_label);
    if (label.empty()) t.fail(r, "empty strategy label");
    const std::string& o = t.cell(r, c_oracle);
    if (o != "0" && o != "1") t.fail(r, fmt::format("column 'oracle': '{}' is not 0 or 1", o));
    const double threshold = t.number(r, c_threshold);
    if (!(threshold > 0) || !std::isfinite(threshold))
      t.fail(r, fmt::format("column 'threshold': {} is not a positive number", t.cell(r, c_threshold)));
    const std::int64_t recovered = t.integer(r, c_recovered), events = t.integer(r, c_events);
    if (recovered < 0) t.fail(r, fmt::format("column 'recovered': {} is negative", recovered));
    if (events < 0) t.fail(r, fmt::format("column 'events': {} is negative", events));
    if (recovered > events) t.fail(r, fmt::format("recovered {} > events {}", recovered, events));
    const bool no_periods = t.cell(r, c_periods).empty();
    std::int64_t n = -1;
    if (!no_periods) {
      n = t.integer(r, c_periods);
      if (n < 0) t.fail(r, fmt::format("column 'periods': {} is negative", n));
    } else if (recovered != 0) {
      t.fail(r, fmt::format("recovered {} with no periods", recovered));
    }

    auto it = std::find_if(curves.begin(), curves.end(), [&](const Curve& c) {
      return c.point == point && c.label == label && same_threshold(c.threshold, threshold);
    });
    if (it == curves.end()) {
      Curve c;
      c.variant = variant;
      c.label = label;
      c.name = t.cell(r, c_name);
      c.oracle = o == "1";
      c.point = point;
      c.threshold = threshold;
      c.events = events;
      c.first_row = r;
      for (std::size_t col = c_point + 1; col < c_label; ++col) c.axes.push_back(t.cell(r, col));
      curves.push_back(std::move(c));
      it = curves.end() - 1;
    } else {
      if (it->events != events)
        t.fail(r, fmt::format("events {} differ from {} on line {} of the same strategy and threshold", events,
                              it->events, t.line(it->first_row)));
      if (it->empty_periods || no_periods)
        t.fail(r, fmt::format("a row without periods must be the only one of its strategy and threshold (see line {})",
                              t.line(it->first_row)));
      if (n <= it->steps.back().first)
        t.fail(r,
               fmt::format("periods {} not after {} (rows must be in ascending periods)", n, it->steps.back().first));
      if (recovered < it->steps.back().second)
        t.fail(r, fmt::format("the cumulative count decreases from {} to {}", it->steps.back().second, recovered));
    }
    if (no_periods)
      it->empty_periods = true;
    else
      it->steps.emplace_back(n, recovered);
    if (std::none_of(thresholds_in_file.begin(), thresholds_in_file.end(),
                     [&](double x) { return same_threshold(x, threshold); }))
      thresholds_in_file.push_back(threshold);
  }
  if (curves.empty()) return {};
  for (double th : opt.thresholds)
    if (std::none_of(thresholds_in_file.begin(), thresholds_in_file.end(),
                     [&](double x) { return same_threshold(x, th); })) {
      std::string list;
      for (double x : thresholds_in_file) list += (list.empty() ? "" : ", ") + fmt::format("{}", x);
      throw Error(ErrorCategory::bad_input,
                  fmt::format("{}: no recovery threshold {}; it has {}", t.path().string(), th, list));
    }

  std::map<std::string, std::string> axis_units;
  if (manifest.is_object() && manifest.contains("axis_units") && manifest["axis_units"].is_object())
    for (const auto& [k, v] : manifest["axis_units"].items())
      if (v.is_string() && !v.get<std::string>().empty()) axis_units[k] = v.get<std::string>();

  std::vector<fs::path> written;
  for (const auto& [point, variant] : point_variant) {
    for (double th : opt.thresholds) {
      std::vector<const Curve*> cs;
      for (const Curve& c : curves)
        if (c.point == point && same_threshold(c.threshold, th) && c.events > 0) cs.push_back(&c);
      if (cs.empty()) continue;  // no target changes at this point
      const Curve* ref = nullptr;
      for (const Curve* c : cs)
        if (c->name == "oracle") {
          ref = c;
          break;
        }

      std::int64_t nmax = 10, ev_min = -1, ev_max = -1;
      for (const Curve* c : cs) {
        if (!c->steps.empty()) nmax = std::max(nmax, c->steps.back().first);
        ev_min = ev_min < 0 ? c->events : std::min(ev_min, c->events);
        ev_max = std::max(ev_max, c->events);
      }
      const double lx1 = std::log10(static_cast<double>(nmax));
      const double wx0 = 0.0, wx1 = (1.0 + kEcdfXMargin) * lx1;
      auto X = [](std::int64_t n) { return std::log10(static_cast<double>(std::max<std::int64_t>(n, 1))); };

      // Staircase of each curve, in world coordinates.
      auto staircase = [&](const Curve& c, std::vector<PLFLT>& x, std::vector<PLFLT>& y) {
        const double ev = static_cast<double>(c.events);
        double f = 0.0;
        std::size_t i = 0;
        for (; i < c.steps.size() && c.steps[i].first <= 1; ++i) f = c.steps[i].second / ev;
        x = {0.0};
        y = {f};
        for (; i < c.steps.size(); ++i) {
          x.push_back(X(c.steps[i].first));
          y.push_back(f);
          f = c.steps[i].second / ev;
          x.push_back(X(c.steps[i].first));
          y.push_back(f);
        }
        x.push_back(lx1);
        y.push_back(f);
      };

      const std::string stem = fmt::format("ecdf-{}-{}-recover{}", point, variant, threshold_tag(th));
      const fs::path png = out_dir / (stem + ".png");
      fs::create_directories(out_dir);
      std::vector<PlColor> cmap{{255, 255, 255}, {0, 0, 0}, {110, 110, 110}, {215, 215, 215}, {255, 255, 255, 0.85}};
      for (int i = 0; i < kPaletteSize; ++i) cmap.push_back(palette_color(i));
      PlplotPng out(png, opt.width, opt.height, cmap);
      plstream& pls = out.pls();
      const double scale = out.char_scale(out.text_px()), lw = out.line_scale();
      pls.schr(0.0, scale);
      pls.vpor(kEcdfViewport[0], kEcdfViewport[1], kEcdfViewport[2], kEcdfViewport[3]);
      pls.wind(wx0, wx1, kEcdfYRange[0], kEcdfYRange[1]);

      // Legend entries and curve styles: the others in palette order, the reference last.
      struct Style {
        const Curve* c;
        LegendEntry e;
      };
      std::vector<Style> styles;
      int k = 0;
      for (const Curve* c : cs) {
        if (c == ref) continue;
        LegendEntry e;
        e.text =
            c->label +
            (c->oracle && c->label.find("[oracle]") == std::string::npos && c->label != "oracle" ? " (oracle)" : "");
        e.line_color = kLine0 + k % kPaletteSize;
        e.line_style = 1 + (k / kPaletteSize) % 8;
        e.line_width = 2.0 * lw;
        e.symbol = kSymbols[static_cast<std::size_t>(k) % std::size(kSymbols)];
        styles.push_back({c, e});
        ++k;
      }
      if (ref) {
        LegendEntry e;
        e.text = ref->label + (ref->label == "oracle" ? " (reference)" : " (oracle, reference)");
        e.line_color = kBlack;
        e.line_style = 3;  // 2 mm dashes, 2 mm gaps
        e.line_width = 3.2 * lw;
        e.symbol = "◆";
        styles.push_back({ref, e});
      }
      std::vector<LegendEntry> entries;
      for (const auto& s : styles) entries.push_back(s.e);

      std::vector<std::pair<double, double>> samples;
      for (const auto& s : styles) {
        std::vector<PLFLT> x, y;
        staircase(*s.c, x, y);
        for (std::size_t i = 0; i + 1 < x.size(); ++i)
          for (double u = 0; u <= 1.0; u += 0.05)
            samples.emplace_back((x[i] + u * (x[i + 1] - x[i]) - wx0) / (wx1 - wx0),
                                 (y[i] + u * (y[i + 1] - y[i]) - kEcdfYRange[0]) / (kEcdfYRange[1] - kEcdfYRange[0]));
      }
      const LegendBox box = place_legend(out, entries, 0.9 * scale, samples);

      pls.col0(kGridGrey);
      pls.width(0.6 * lw);
      pls.box("gl", 0.0, 0, "g", 0.1, 0);
      pls.width(1.0 * lw);
      for (const auto& s : styles) {
        std::vector<PLFLT> x, y;
        staircase(*s.c, x, y);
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
      pls.width(1.0 * lw);
      pls.col0(kBlack);
      pls.box(label_short_log_axis(out, 'x', wx0, wx1) ? "bcstl" : "bcnstl", 0.0, 0, "bcnstv", 0.2, 2);
      draw_legend(out, entries, box, 0.9 * scale, kLegendBg, kGrey);

      // Labels and title.
      pls.col0(kBlack);
      pls.mtex("b", 3.4, 0.5, 0.5, "periods after the target change");
      pls.mtex("l", 4.6, 0.5, 0.5, "fraction of target changes recovered");
      std::vector<std::string> where;
      for (std::size_t a = 0; a < axes.size(); ++a) {
        const std::string& v = cs.front()->axes[a];
        if (v.empty() || strategy_axis_tag(cs.front()->label, axes[a], v)) continue;
        const auto u = axis_units.find(axes[a]);
        where.push_back(axes[a] + "=" + v + (u != axis_units.end() ? " " + u->second : ""));
      }
      std::vector<std::string> parts{fmt::format("point {} ({})", point, variant)};
      for (std::size_t i = 0; i < where.size(); ++i) parts[0] += (i == 0 ? ": " : ", ") + where[i];
      parts.push_back(ev_min == ev_max ? fmt::format("{} target changes", ev_min)
                                       : fmt::format("{}–{} target changes", ev_min, ev_max));
      if (!ref) parts.push_back("no oracle strategy in this run");
      draw_titles(out, scale, fmt::format("Recovery after target changes: chord < {}", th), parts);
      out.commit();
      written.push_back(png);
    }
  }
  return written;
}

}  // namespace poltrack::render
