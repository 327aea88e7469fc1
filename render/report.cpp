#include "render/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>

#include "framework/core/error.hpp"
#include "framework/core/temp_file.hpp"
#include "framework/format/results_layout.hpp"
#include "framework/format/trace_path.hpp"
#include "render/html.hpp"
#include "render/labels.hpp"
#include "render/report_sections.hpp"
#include "render/strategy_style.hpp"

namespace poltrack::render {
namespace fs = std::filesystem;

namespace report {
namespace {

// The page's look, inline: nothing is fetched.
constexpr std::string_view kStyle = R"(
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; margin: 1.5em auto; max-width: 1400px;
       padding: 0 1em; color: #222; line-height: 1.35; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; } h2 { border-bottom: 1px solid #ccc; margin-top: 1.6em; }
nav a { margin-right: 1em; }
table { border-collapse: collapse; margin: 0.8em 0 1.2em; font-size: 0.88em; }
caption { text-align: left; font-weight: bold; padding: 0.3em 0; }
th, td { border: 1px solid #ddd; padding: 0.25em 0.5em; vertical-align: top; text-align: left; }
th { background: #f3f3f3; }
table.keys th { display: none; } table.keys td:first-child { color: #555; white-space: nowrap; }
table.grid td { text-align: right; white-space: nowrap; } table.grid td:first-child { text-align: left; }
.scroll { overflow-x: auto; }
.swatch { display: inline-block; width: 2em; height: 0; border-top: 3px solid; vertical-align: middle;
          margin-right: 0.4em; }
.mean { font-weight: bold; } .ci, .sub, .def { color: #555; } .sub { font-size: 0.9em; }
.flag, .none { color: #a33; } .opt { display: inline-block; margin-right: 0.8em; white-space: nowrap; }
.figures { display: grid; grid-template-columns: repeat(auto-fill, minmax(420px, 1fr)); gap: 1em; }
figure { margin: 0; border: 1px solid #eee; padding: 0.4em; }
figure img { width: 100%; height: auto; display: block; }
figcaption { font-size: 0.8em; color: #555; word-break: break-all; }
#missing { background: #fdd; border: 1px solid #a33; padding: 0.5em; }
)";

// Flags every figure that did not load (a moved or deleted file), on the page and in
// the console; marks the body with the counts, which the browser test reads.
constexpr std::string_view kScript = R"(
window.addEventListener('load', function () {
  var images = Array.prototype.slice.call(document.images);
  var bad = images.filter(function (i) { return !i.complete || i.naturalWidth === 0; });
  document.body.setAttribute('data-images', images.length);
  document.body.setAttribute('data-images-loaded', images.length - bad.length);
  if (bad.length === 0) return;
  var box = document.getElementById('missing');
  box.hidden = false;
  box.textContent = bad.length + ' figure(s) did not load: ' +
      bad.map(function (i) { return i.getAttribute('src'); }).join(', ');
  console.error(box.textContent);
});
)";

// What each kind of figure shows, as headings.
const std::map<std::string_view, std::string_view>& kind_titles() {
  static const std::map<std::string_view, std::string_view> titles{
      {"comparison-", "Metrics against each swept axis"},
      {"heatmap-", "Metrics over two swept axes"},
      {"distribution-", "Distributions over the trials"},
      {"timeline-", "Chord error over time, mean over the traced trials"},
      {"ecdf-", "Periods to recover after a change"},
      {"sop-speeds", "Speed of the input SOP"},
      {"sphere-", "Traced trials on the Poincaré sphere"},
      {"timeseries-", "Traced trials against time"},
      {"animation-", "Animations of traced trials"}};
  return titles;
}

std::string_view kind_of(const std::string& name) {
  for (std::string_view k : layout::kFigureKinds)
    if (name.rfind(k, 0) == 0) return k;
  return {};
}

// One figure: its stem and the extensions it is written in.
struct FigureFiles {
  std::string stem;
  std::set<std::string> extensions;
};

std::string figure_html(const FigureFiles& f, const fs::path& dir, const fs::path& page_dir) {
  const auto href = [&](const std::string& ext) {
    return html_escape(relative_href(dir / (f.stem + "." + ext), page_dir));
  };
  std::string links;
  for (const std::string& ext : f.extensions) links += fmt::format(" <a href=\"{}\">{}</a>", href(ext), ext);
  std::string picture;
  for (const char* ext : {"png", "svg"})
    if (picture.empty() && f.extensions.count(ext))
      picture = fmt::format("<a href=\"{0}\"><img src=\"{0}\" alt=\"{1}\"></a>", href(ext), html_escape(f.stem));
  return fmt::format("<figure>{}<figcaption>{}:{}</figcaption></figure>\n", picture, html_escape(f.stem), links);
}

std::string meaning_of(layout::Export e) {
  switch (e) {
    case layout::Export::summary:
      return "per point and strategy: every metric's mean, sd, 95% t-interval and n";
    case layout::Export::comparison:
      return "paired differences with the baseline on the same trials";
    case layout::Export::trials:
      return "one row per trial: its seed, calibrated estimates, metrics and properties";
    case layout::Export::recovery:
      return "the ECDF of periods to recover after target changes";
    case layout::Export::ert:
      return "expected running time to recover, per event and threshold";
    case layout::Export::transient_recovery:
      return "the ECDF of periods to recover after the drift's transients";
  }
  return "";
}

std::string file_row(const fs::path& file, const fs::path& page_dir, const std::string& meaning) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(file, ec);
  const std::string bytes = ec             ? "missing"
                            : size < 10000 ? fmt::format("{} B", size)
                                           : fmt::format("{} kB", rounded(static_cast<double>(size) / 1000, 3));
  return fmt::format("<tr><td><a href=\"{}\">{}</a></td><td>{}</td><td>{}</td></tr>\n",
                     html_escape(relative_href(file, page_dir)), html_escape(file.filename().string()), bytes,
                     html_escape(meaning));
}

}  // namespace

std::string strategy_cell(const std::string& label, bool oracle) {
  const StrategyStyle s = strategy_style(label, oracle);
  return fmt::format("<span class=\"swatch\" style=\"border-top-color: rgb({},{},{}); border-top-style: {}\"></span>{}",
                     s.color.r, s.color.g, s.color.b, s.line_style == 1 ? "solid" : "dashed",
                     html_escape(strategy_legend(label, oracle)));
}

std::string relative_href(const fs::path& target, const fs::path& from_dir) {
  const fs::path rel =
      fs::absolute(target).lexically_normal().lexically_relative(fs::absolute(from_dir).lexically_normal());
  std::string out;
  for (const fs::path& part : rel.empty() ? target : rel) {
    if (!out.empty()) out += '/';
    for (const unsigned char c : part.string()) {
      if (std::isalnum(c) || std::string_view("-._~=[],+").find(static_cast<char>(c)) != std::string_view::npos)
        out += static_cast<char>(c);
      else
        out += fmt::format("%{:02X}", c);
    }
  }
  return out;
}

std::string figures(const fs::path& dir, const fs::path& page_dir) {
  std::map<std::string_view, std::map<std::string, FigureFiles>> by_kind;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    std::string ext = e.path().extension().string();
    const std::string_view kind = kind_of(name);
    if (kind.empty() || ext.size() < 2 || !e.is_regular_file()) continue;
    ext.erase(0, 1);
    const bool known =
        ext == layout::kAnimationFormat ||
        std::find(layout::kFigureFormats.begin(), layout::kFigureFormats.end(), ext) != layout::kFigureFormats.end();
    if (!known) continue;
    FigureFiles& f = by_kind[kind][e.path().stem().string()];
    f.stem = e.path().stem().string();
    f.extensions.insert(ext);
  }
  std::string out = "<section id=\"figures\"><h2>Figures</h2>\n";
  if (by_kind.empty()) out += "<p>This folder has no figures yet (<code>poltrack render</code> draws them).</p>\n";
  for (const auto& [kind, title] : kind_titles()) {
    const auto it = by_kind.find(kind);
    if (it == by_kind.end()) continue;
    out += fmt::format("<h3>{} ({})</h3>\n<div class=\"figures\">\n", html_escape(title), it->second.size());
    for (const auto& [stem, f] : it->second) out += figure_html(f, dir, page_dir);
    out += "</div>\n";
  }
  return out + "</section>\n";
}

std::string files(const fs::path& dir, const Manifest& manifest, const fs::path& page_dir) {
  std::string out =
      "<section id=\"files\"><h2>Files</h2>\n<table><thead><tr><th>file</th><th>size</th><th>what it "
      "holds</th></tr></thead><tbody>\n";
  out += file_row(dir / layout::kManifest, page_dir, "the run's configuration, machine, strategies and metric table");
  for (std::size_t k = 0; k < layout::kExports.size(); ++k)
    if (manifest.lists(layout::kExports[k]))
      out += file_row(dir / layout::kExports[k], page_dir, meaning_of(static_cast<layout::Export>(k)));
  out += "</tbody></table>\n";
  std::vector<std::string> traces;
  std::size_t absent = 0;
  for (const std::string& f : manifest.files) {
    std::error_code ec;
    if (!parse_trace_path(f)) continue;
    if (fs::exists(dir / f, ec))
      traces.push_back(f);
    else
      ++absent;
  }
  if (absent > 0)
    out += fmt::format(
        "<p>{} trace(s) the manifest lists are not in this folder (kept or copied without them; "
        "<code>poltrack run</code> of its configuration writes them again).</p>\n",
        absent);
  if (!traces.empty()) {
    out += fmt::format("<details><summary>{} trace(s): one row per period of a traced trial</summary><ul>\n",
                       traces.size());
    for (const std::string& t : traces)
      out += fmt::format("<li><a href=\"{}\">{}</a></li>\n", html_escape(relative_href(dir / t, page_dir)),
                         html_escape(t));
    out += "</ul></details>\n";
  }
  return out + "</section>\n";
}

}  // namespace report

void write_report(const fs::path& dir, const Manifest& manifest, const fs::path& figures_dir, const fs::path& file,
                  const ReportOptions& opt) {
  const fs::path page_dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  std::string page = fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<title>poltrack: {0}</title>\n<style>{1}</style>\n<script>{2}</script>\n</head><body>\n"
      "<h1>poltrack results: {0}</h1>\n<p id=\"missing\" hidden></p>\n"
      "<nav><a href=\"#conditions\">Conditions</a><a href=\"#strategies\">Strategies</a>"
      "<a href=\"#results\">Results</a><a href=\"#figures\">Figures</a><a href=\"#files\">Files</a></nav>\n",
      html_escape(manifest.experiment), report::kStyle, report::kScript);
  page += "<div class=\"scroll\">" + report::conditions(manifest, opt.units) + "</div>\n";
  page += "<div class=\"scroll\">" + report::strategies(manifest, opt.units) + "</div>\n";
  page += "<div class=\"scroll\">" + report::results(dir, manifest, opt.metrics) + "</div>\n";
  page += report::figures(figures_dir, page_dir);
  page += report::files(dir, manifest, page_dir);
  page += "</body></html>\n";
  const fs::path tmp = temp_path_for(file);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << page;
    out.close();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw Error(ErrorCategory::internal, fmt::format("{}: cannot write the report (disk full?)", file.string()));
    }
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove(tmp, ec);
    throw Error(ErrorCategory::internal, fmt::format("{}: cannot write the report: {}", file.string(), why));
  }
}

}  // namespace poltrack::render
