#include "render/sop_speeds.hpp"
#include "framework/core/error.hpp"
#include "framework/format/results_layout.hpp"

#include <fmt/format.h>
#include <plstream.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>

#include "render/comparison.hpp"
#include "render/plplot_figure.hpp"
#include "render/trace_file.hpp"

namespace poltrack::render {
namespace fs = std::filesystem;

namespace {

enum : int { kWhite = 0, kBlack = 1, kGrey = 2, kGridGrey = 3, kLegendBg = 4, kLine0 = 5 };

// --- reading ---------------------------------------------------------------------

// "0-reproduction" -> (0, "reproduction"); the variant may hold '-' itself.
std::pair<std::int64_t, std::string> split_point_variant(const std::string& pv, const std::string& rel) {
  const auto dash = pv.find('-');
  const std::string digits = pv.substr(0, dash);
  if (dash == std::string::npos || digits.empty() || digits.size() > 9 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    throw std::runtime_error(fmt::format("{}: '{}' is not <point>-<variant>", rel, pv));
  return {std::stoll(digits), pv.substr(dash + 1)};
}

// The strategy label of "traces/<point>-<variant>/<label>/trial_<k>.csv" (its folder).
std::string label_of(const std::string& rel) { return fs::path(rel).parent_path().filename().string(); }

// The point's loop period T.
double period_of(const Manifest& manifest, std::int64_t point, const fs::path& results_dir) {
  if (const auto t = manifest.period_s(point)) return *t;
  throw std::runtime_error(fmt::format("{}: no loop period of point {} (config.points[{}].period_s, a positive number)",
                                       (results_dir / layout::kManifest).string(), point, point));
}

// Speeds of one trace's consecutive periods, added to `into`.
void add_trace(const TraceFile& t, const std::string& rel, PointSpeeds& into) {
  for (std::size_t k = 1; k < t.s_in.size(); ++k) {
    const double v = sop_speed(t.s_in[k - 1], t.s_in[k], into.period_s);
    if (!std::isfinite(v))
      throw std::runtime_error(fmt::format("{}: the SOP speed at period {} is not finite (loop period {} s)", rel,
                                           t.period[k], into.period_s));
    if (v == 0.0)
      ++into.at_rest;
    else
      into.moving.push_back(v);
  }
  ++into.trials;
}

// --- numbers for the legend -----------------------------------------------------

// Two significant digits: 6.3, 63, 630, 6.3e3, 6.3e-2.
std::string short_number(double x) {
  if (x == 0.0) return "0";
  int e = static_cast<int>(std::floor(std::log10(x)));
  double m = x / std::pow(10.0, e);
  if (std::round(m * 10.0) >= 100.0) m /= 10.0, ++e;  // 9.96 rounds to 10
  if (e >= 0 && e <= 2) return fmt::format("{:.{}f}", x, std::max(0, 1 - e));
  return fmt::format("{:.1f}e{}", m, e);
}

// "80%", never "100%" or "0%" unless exact.
std::string percent(std::int64_t part, std::int64_t whole) {
  const double p = 100.0 * static_cast<double>(part) / static_cast<double>(whole);
  if (part < whole && p > 99.9) return ">99.9%";
  if (part > 0 && p < 0.001) return "<0.001%";
  return fmt::format("{:.3g}%", p);
}

// ": drift.speed=1000 rad/s, ..." from the manifest's config.points[P].axes.
std::string axes_text(const Manifest& manifest, std::int64_t point) {
  const std::optional<ManifestPoint> at = manifest.point(point);
  if (!at) return "";
  const std::map<std::string, std::string> units = axis_units_of(manifest);
  std::string s;
  for (const SweepValue& v : at->axes) {
    const auto u = units.find(v.axis);
    s += ", " + v.axis + "=" + v.value + (u != units.end() ? " " + u->second : "");
  }
  return s;
}

std::string legend_text(const PointSpeeds& p, const Manifest& manifest) {
  std::string s = fmt::format("point {} ({}){}", p.point, p.variant, axes_text(manifest, p.point));
  if (p.periods() == 0) return s + ": fewer than two periods traced";
  s += fmt::format(": median {}, p99 {} rad/s", short_number(p.quantile(0.5)), short_number(p.quantile(0.99)));
  if (p.at_rest > 0) s += fmt::format(", {} of periods at rest", percent(p.at_rest, p.periods()));
  return s;
}

// --- drawing ---------------------------------------------------------------------

// The indices of `moving` drawn as steps: all of them, or kSopSpeedMaxSteps spread evenly
// in rank (quantiles); each moved to the last of its run of equal speeds, so that the
// curve is exact at every step it draws and wholly exact for tied speeds.
std::vector<std::size_t> step_indices(const std::vector<double>& moving) {
  const std::size_t m = moving.size();
  std::vector<std::size_t> idx;
  const std::size_t k = std::min(m, kSopSpeedMaxSteps);
  for (std::size_t j = 0; j < k; ++j) {
    const std::size_t i = k == 1 ? m - 1 : j * (m - 1) / (k - 1);
    const auto last = std::upper_bound(moving.begin(), moving.end(), moving[i]) - moving.begin() - 1;
    const auto li = static_cast<std::size_t>(last);
    if (idx.empty() || idx.back() != li) idx.push_back(li);
  }
  return idx;
}

// The staircase of a point in world coordinates (x = log10 speed from wx0 to wx1):
// flat at the fraction at rest up to the slowest speed, a step at each drawn speed.
void staircase(const PointSpeeds& p, double wx0, double wx1, std::vector<PLFLT>& x, std::vector<PLFLT>& y) {
  x.clear();
  y.clear();
  if (p.periods() == 0) return;
  const double n = static_cast<double>(p.periods()), rest = static_cast<double>(p.at_rest);
  double f = rest / n;
  x.push_back(wx0);
  y.push_back(f);
  for (std::size_t i : step_indices(p.moving)) {
    const double lx = std::log10(p.moving[i]);
    x.push_back(lx);
    y.push_back(f);
    f = (rest + static_cast<double>(i) + 1.0) / n;
    x.push_back(lx);
    y.push_back(f);
  }
  x.push_back(wx1);
  y.push_back(f);
}

// The x window (log10 rad/s): every moving speed with a margin, at least half a decade
// either side of a single speed; 1 .. 10 rad/s when nothing moved.
std::pair<double, double> x_window(const std::vector<PointSpeeds>& points) {
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (const auto& p : points)
    if (!p.moving.empty()) {
      lo = std::min(lo, std::log10(p.moving.front()));
      hi = std::max(hi, std::log10(p.moving.back()));
    }
  if (lo > hi) return {0.0, 1.0};
  const double pad = std::max(0.05 * (hi - lo), hi - lo < 0.5 ? 0.5 : 0.1);
  return {lo - pad, hi + pad};
}

struct Style {
  const PointSpeeds* p;
  LegendEntry e;
};

// Palette colors in point order. Points of one drift and seed have identical curves:
// each drawn thinner than the one before it, so an earlier curve shows as the outline of
// a later one instead of vanishing beneath it.
std::vector<Style> styles_of(const std::vector<PointSpeeds>& points, const Manifest& manifest, double lw) {
  std::vector<Style> styles;
  const std::size_t n = points.size();
  for (std::size_t k = 0; k < n; ++k) {
    LegendEntry e;
    e.text = legend_text(points[k], manifest);
    const int i = static_cast<int>(k);
    e.line_color = kLine0 + i % kPaletteSize;
    e.line_style = 1 + (i / kPaletteSize) % 8;
    e.line_width = lw * (n > 1 ? 4.0 - 2.0 * static_cast<double>(k) / static_cast<double>(n - 1) : 2.0);
    styles.push_back({&points[k], e});
  }
  return styles;
}

// Points along every curve in viewport fractions, for the legend to avoid.
std::vector<std::pair<double, double>> curve_samples(const std::vector<Style>& styles, double wx0, double wx1) {
  std::vector<std::pair<double, double>> samples;
  std::vector<PLFLT> x, y;
  for (const auto& s : styles) {
    staircase(*s.p, wx0, wx1, x, y);
    for (std::size_t i = 0; i + 1 < x.size(); ++i)
      for (double u = 0; u <= 1.0; u += 0.05)
        samples.emplace_back(
            (x[i] + u * (x[i + 1] - x[i]) - wx0) / (wx1 - wx0),
            (y[i] + u * (y[i + 1] - y[i]) - kSopSpeedYRange[0]) / (kSopSpeedYRange[1] - kSopSpeedYRange[0]));
  }
  return samples;
}

void draw_curves(plstream& pls, const std::vector<Style>& styles, double wx0, double wx1) {
  std::vector<PLFLT> x, y;
  for (const auto& s : styles) {
    staircase(*s.p, wx0, wx1, x, y);
    if (x.empty()) continue;
    pls.col0(s.e.line_color);
    pls.width(s.e.line_width);
    pls.lsty(s.e.line_style);
    pls.line(static_cast<PLINT>(x.size()), x.data(), y.data());
    pls.lsty(1);
  }
}

// The subtitle: how many trials each curve holds, and why one strategy's traces suffice.
std::vector<std::string> title_parts(const std::vector<PointSpeeds>& points) {
  std::int64_t lo = points.front().trials, hi = lo;
  bool moved = false;
  for (const auto& p : points) {
    lo = std::min(lo, p.trials);
    hi = std::max(hi, p.trials);
    moved = moved || !p.moving.empty();
  }
  std::vector<std::string> parts{lo == hi ? fmt::format("{} traced trial{} per point", lo, lo == 1 ? "" : "s")
                                          : fmt::format("{}–{} traced trials per point", lo, hi),
                                 "one strategy's traces per point (the drift is the same for all)"};
  if (!moved) parts.push_back("the SOP never moved");
  return parts;
}

void check_options(const SopSpeedOptions& opt) {
  if (opt.width < 200 || opt.height < 200 || opt.width > 20000 || opt.height > 20000)
    throw Error(ErrorCategory::bad_input,
                fmt::format("SOP-speed figure size {}x{} out of range (200 .. 20000 px)", opt.width, opt.height));
}

std::vector<fs::path> draw_speeds(const std::vector<PointSpeeds>& points, const Manifest& manifest,
                                  const SopSpeedOptions& opt, const fs::path& out_dir) {
  const auto window = x_window(points);
  const double wx0 = window.first, wx1 = window.second;
  fs::create_directories(out_dir);
  std::vector<PlColor> cmap{{255, 255, 255}, {0, 0, 0}, {110, 110, 110}, {215, 215, 215}, {255, 255, 255, 0.85}};
  for (int i = 0; i < kPaletteSize; ++i) cmap.push_back(palette_color(i));
  return draw_figure(out_dir / "sop-speeds", opt.formats, opt.width, opt.height, cmap, [&](PlplotFigure& out) {
    plstream& pls = out.pls();
    const double scale = out.char_scale(out.text_px()), lw = out.line_scale();
    pls.schr(0.0, scale);
    pls.vpor(kSopSpeedViewport[0], kSopSpeedViewport[1], kSopSpeedViewport[2], kSopSpeedViewport[3]);
    pls.wind(wx0, wx1, kSopSpeedYRange[0], kSopSpeedYRange[1]);

    const std::vector<Style> styles = styles_of(points, manifest, lw);
    std::vector<LegendEntry> entries;
    for (const auto& s : styles) entries.push_back(s.e);
    const LegendBox box = place_legend(out, entries, 0.9 * scale, curve_samples(styles, wx0, wx1));

    pls.col0(kGridGrey);
    pls.width(0.6 * lw);
    pls.box("gl", 0.0, 0, "g", 0.1, 0);
    draw_curves(pls, styles, wx0, wx1);
    pls.width(1.0 * lw);
    pls.col0(kBlack);
    pls.box(label_short_log_axis(out, 'x', wx0, wx1) ? "bcstl" : "bcnstl", 0.0, 0, "bcnstv", 0.2, 2);
    draw_legend(out, entries, box, 0.9 * scale, kLegendBg, kGrey);

    pls.col0(kBlack);
    pls.mtex("b", 3.4, 0.5, 0.5, "SOP speed (rad/s)");
    pls.mtex("l", 4.6, 0.5, 0.5, "fraction of periods");
    draw_titles(out, scale, "Input SOP speed per period", title_parts(points));
  });
}

}  // namespace

double PointSpeeds::quantile(double q) const {
  const std::int64_t n = periods();
  if (n == 0) return 0.0;
  // Nearest rank; the 1e-9 keeps 0.99 * 100 (99.00000000000001) at rank 99.
  const auto rank =
      std::clamp<std::int64_t>(static_cast<std::int64_t>(std::ceil(q * static_cast<double>(n) - 1e-9)), 1, n);
  return rank <= at_rest ? 0.0 : moving[static_cast<std::size_t>(rank - at_rest - 1)];
}

double sop_speed(const Stokes& a, const Stokes& b, double period_s) {
  // atan2 of |a×b| and a·b is accurate at every angle (acos of the dot loses small ones).
  const double angle = std::atan2(a.cross(b).norm(), a.dot(b));
  return angle < kRestAngle ? 0.0 : angle / period_s;
}

std::vector<PointSpeeds> collect_sop_speeds(const fs::path& results_dir, const Manifest& manifest,
                                            const std::vector<std::pair<std::string, std::string>>& traces) {
  std::map<std::int64_t, PointSpeeds> by_point;  // sweep order
  std::set<std::string> seen;
  for (const auto& [rel, pv] : traces) {
    const auto [point, variant] = split_point_variant(pv, rel);
    auto [it, fresh] = by_point.try_emplace(point);
    PointSpeeds& p = it->second;
    if (fresh) {
      p.point = point;
      p.variant = variant;
      p.label = label_of(rel);
      p.period_s = period_of(manifest, point, results_dir);
    } else if (p.variant != variant) {
      throw std::runtime_error(
          fmt::format("{}: point {} is of variant '{}' in another trace, here '{}'", rel, point, p.variant, variant));
    }
    // The drift is the same for every strategy: a second label would count its periods again.
    if (label_of(rel) != p.label || !seen.insert(rel).second) continue;
    add_trace(read_trace(results_dir / rel), rel, p);
  }
  std::vector<PointSpeeds> out;
  for (auto& [point, p] : by_point) {
    std::sort(p.moving.begin(), p.moving.end());
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<fs::path> render_sop_speeds(const fs::path& results_dir, const Manifest& manifest,
                                        const std::vector<std::pair<std::string, std::string>>& traces,
                                        const SopSpeedOptions& opt, const fs::path& out_dir) {
  check_options(opt);
  if (traces.empty()) return {};
  const std::vector<PointSpeeds> points = collect_sop_speeds(results_dir, manifest, traces);
  return draw_speeds(points, manifest, opt, out_dir);
}

}  // namespace poltrack::render
