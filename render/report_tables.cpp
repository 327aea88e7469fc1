#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "framework/format/columns.hpp"
#include "framework/format/results_layout.hpp"
#include "render/bootstrap.hpp"
#include "render/csv_table.hpp"
#include "render/html.hpp"
#include "render/labels.hpp"
#include "render/report_sections.hpp"
#include "render/trial_values.hpp"

namespace poltrack::render::report {
namespace {

namespace fs = std::filesystem;

// A grid of cells by point (rows) and strategy label (columns, in order of appearance).
struct Grid {
  std::vector<std::int64_t> points;
  std::vector<std::string> labels;
  std::map<std::pair<std::int64_t, std::string>, std::string> cells;
  void put(std::int64_t point, const std::string& label, std::string cell) {
    if (std::find(points.begin(), points.end(), point) == points.end()) points.push_back(point);
    if (std::find(labels.begin(), labels.end(), label) == labels.end()) labels.push_back(label);
    cells[{point, label}] = std::move(cell);
  }
};

std::string point_text(const Manifest& m, std::int64_t point) {
  const std::optional<ManifestPoint> p = m.point(point);
  std::string text = std::to_string(point);
  if (!p) return text;
  if (!p->variant.empty()) text += " · " + html_escape(p->variant);
  if (!p->axes.empty()) text += "<br><span class=\"sub\">" + html_escape(sweep_text(p->axes, m.axis_units)) + "</span>";
  return text;
}

HtmlTable grid_table(const Manifest& m, const Grid& g, const std::string& caption) {
  HtmlTable t;
  t.caption = caption;
  t.css_class = "grid";
  t.header = {"point"};
  for (const std::string& label : g.labels) {
    const ManifestStrategy* s = nullptr;
    for (std::int64_t p : g.points)
      if (!s) s = m.strategy(p, label);
    t.header.push_back(strategy_cell(label, s && s->oracle));
  }
  for (std::int64_t p : g.points) {
    std::vector<std::string> row{point_text(m, p)};
    for (const std::string& label : g.labels) {
      const auto it = g.cells.find({p, label});
      row.push_back(it == g.cells.end() ? "" : it->second);
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

std::string interval_text(double lo, double hi) {
  return fmt::format("<span class=\"ci\">[{}, {}]</span>", rounded(lo, 3), rounded(hi, 3));
}

const QuantityInfo* info_of(const Manifest& m, const std::string& metric) {
  for (const auto* table : {&m.metrics, &m.properties})
    if (const auto it = table->find(metric); it != table->end()) return &it->second;
  return nullptr;
}

// What the summary's cells need of one metric, and whether its intervals are bootstrap ones.
struct SummaryColumns {
  std::size_t mean, lo, hi;
  std::optional<std::size_t> n;
};

std::string summary_cell(const CsvTable& t, std::size_t r, const SummaryColumns& c, const MeanInterval* iv) {
  const std::optional<double> mean = parse_number(t.cell(r, c.mean));
  if (!mean || !std::isfinite(*mean)) return "<span class=\"none\">undefined</span>";
  std::string cell = "<span class=\"mean\">" + rounded(*mean, 4) + "</span><br>";
  if (iv) {
    if (iv->defined()) return cell + interval_text(iv->lo, iv->hi);
    return cell + fmt::format("<span class=\"flag\">n = {}: no interval</span>", iv->n);
  }
  const std::optional<double> lo = parse_number(t.cell(r, c.lo)), hi = parse_number(t.cell(r, c.hi));
  if (lo && hi && std::isfinite(*lo) && std::isfinite(*hi)) return cell + interval_text(*lo, *hi) + "<sup>t</sup>";
  return cell + "<span class=\"flag\">no interval</span>";
}

std::string summary_table(const Manifest& m, const CsvTable& t, const std::string& metric, const TrialValues* values) {
  const SummaryColumns c{t.column(columns::of(metric, columns::mean)), t.column(columns::of(metric, columns::ci95_lo)),
                         t.column(columns::of(metric, columns::ci95_hi)), t.find(columns::of(metric, columns::n))};
  const std::size_t c_point = t.column(columns::point), c_label = t.column(columns::strategy);
  Grid g;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const std::int64_t point = t.integer(r, c_point);
    const std::string& label = t.cell(r, c_label);
    std::optional<MeanInterval> iv;
    if (values) iv = mean_interval_of(*values, point, label, metric);
    g.put(point, label, summary_cell(t, r, c, iv ? &*iv : nullptr));
  }
  const std::string how = values ? fmt::format(
                                       "95% BCa bootstrap interval of the mean over the trials ({} resamples; "
                                       "none under {} values)",
                                       kBootstrapResamples, kMinValuesForInterval)
                                 : "95% Student-t interval (<sup>t</sup>; trials.csv is not listed)";
  return grid_table(m, g, "Mean over the trials, " + how).html();
}

std::string comparison_table(const Manifest& m, const CsvTable& t, const std::string& metric) {
  const std::size_t c_point = t.column(columns::point), c_label = t.column(columns::strategy),
                    c_metric = t.column("metric"), c_base = t.column("baseline"), c_pairs = t.column("pairs"),
                    c_diff = t.column("mean_diff"), c_lo = t.column("ci95_lo"), c_hi = t.column("ci95_hi"),
                    c_p = t.column("wilcoxon_p");
  Grid g;
  std::string baseline;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    if (t.cell(r, c_metric) != metric) continue;
    baseline = t.cell(r, c_base);
    const std::optional<double> d = parse_number(t.cell(r, c_diff)), lo = parse_number(t.cell(r, c_lo)),
                                hi = parse_number(t.cell(r, c_hi)), p = parse_number(t.cell(r, c_p));
    std::string cell = d && std::isfinite(*d) ? "<span class=\"mean\">" + rounded(*d, 3) + "</span>" : "undefined";
    if (lo && hi && std::isfinite(*lo) && std::isfinite(*hi)) cell += "<br>" + interval_text(*lo, *hi);
    cell += fmt::format("<br><span class=\"sub\">p = {}, {} pairs</span>", p ? rounded(*p, 2) : "—",
                        html_escape(t.cell(r, c_pairs)));
    g.put(t.integer(r, c_point), t.cell(r, c_label), cell);
  }
  if (g.cells.empty()) return "";
  return grid_table(m, g,
                    fmt::format("Paired difference strategy − {} on the same trials: mean, 95% Student-t interval, "
                                "two-sided Wilcoxon signed-rank p",
                                html_escape(baseline)))
      .html();
}

std::string metric_heading(const Manifest& m, const std::string& metric) {
  const QuantityInfo* info = info_of(m, metric);
  std::string h = "<h3 id=\"metric-" + html_escape(metric) + "\">" + html_escape(metric);
  if (info && !info->unit.empty() && info->unit != "1") h += " (" + html_escape(info->unit) + ")";
  h += "</h3>\n";
  if (info && !info->definition.empty()) h += "<p class=\"def\">" + html_escape(info->definition) + "</p>\n";
  return h;
}

}  // namespace

std::string results(const fs::path& dir, const Manifest& m, const std::vector<std::string>& metrics) {
  const std::string_view summary = layout::file_of(layout::Export::summary);
  if (!m.lists(summary))
    return fmt::format("<section id=\"results\"><h2>Results</h2><p>The manifest lists no {}.</p></section>\n", summary);
  const CsvTable t = CsvTable::read(dir / summary, "summary");
  std::optional<CsvTable> comparison;
  if (const std::string_view c = layout::file_of(layout::Export::comparison); m.lists(c))
    comparison = CsvTable::read(dir / c, "comparison table");
  std::vector<bool> per_trial;
  const std::optional<TrialValues> values = read_listed_trial_values(dir, m, metrics, per_trial);
  std::string out = "<section id=\"results\"><h2>Results</h2>\n";
  for (std::size_t k = 0; k < metrics.size(); ++k) {
    out += metric_heading(m, metrics[k]);
    if (!t.find(columns::of(metrics[k], columns::mean))) {
      out += fmt::format("<p class=\"flag\">{} has no column {}.</p>\n", summary,
                         html_escape(columns::of(metrics[k], columns::mean)));
      continue;
    }
    out += summary_table(m, t, metrics[k], per_trial[k] ? &*values : nullptr);
    if (comparison) out += comparison_table(m, *comparison, metrics[k]);
  }
  return out + "</section>\n";
}

}  // namespace poltrack::render::report
