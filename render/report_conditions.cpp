#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "render/html.hpp"
#include "render/labels.hpp"
#include "render/report_sections.hpp"

namespace poltrack::render::report {
namespace {

using json = nlohmann::json;

// One option of a point or strategy: where it is, its value as text, its unit.
struct Option {
  std::string path, value, unit;
};

// Where a value stands: its path with indices (shown), the same with [] for indices
// (the framework's unit keys), and from the innermost plugin section on ("drift[scrambler]").
struct Place {
  std::string shown, plain, plugin;
  Place child(const std::string& key) const {
    return {join(shown, key), join(plain, key), plugin.empty() ? "" : join(plugin, key)};
  }
  static std::string join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }
};

// The key naming an object's plugin, and the section name its units are kept under.
constexpr std::array<std::pair<std::string_view, std::string_view>, 4> kSelectors{
    {{"plant", ""}, {"model", "device"}, {"strategy", "strategy"}, {"method", "calibration"}}};

std::string scalar_text(const json& v) {
  if (v.is_number_float()) return rounded(v.get<double>(), 6);
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

std::string value_text(const json& v) {
  if (!v.is_array()) return scalar_text(v);
  std::string out;
  for (const json& x : v) out += (out.empty() ? "" : ", ") + value_text(x);
  return "[" + out + "]";
}

std::string unit_of(const Place& at, const OptionUnits& units) {
  for (const std::string* key : {&at.plugin, &at.plain}) {
    const auto it = key->empty() ? units.end() : units.find(*key);
    if (it != units.end()) return it->second;
  }
  return "";
}

// An object's place for its keys: under its plugin's name when it names one.
Place entered(const json& o, Place at) {
  const std::string last = at.plain.substr(at.plain.rfind('.') + 1);
  for (const auto& [key, section] : kSelectors) {
    const auto it = o.find(std::string(key));
    if (it == o.end() || !it->is_string()) continue;
    const std::string name = section.empty() ? last : std::string(section);
    at.plugin = fmt::format("{}[{}]", name, it->get<std::string>());
    break;
  }
  return at;
}

void flatten(const json& v, const Place& at, const OptionUnits& units, std::vector<Option>& out) {
  const bool objects =
      v.is_array() && !v.empty() && std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_object(); });
  if (v.is_object()) {
    const Place in = entered(v, at);
    for (const auto& [key, x] : v.items()) flatten(x, in.child(key), units, out);
  } else if (objects) {
    for (std::size_t k = 0; k < v.size(); ++k)
      flatten(v[k], {fmt::format("{}[{}]", at.shown, k), at.plain + "[]", at.plugin.empty() ? "" : at.plugin + "[]"},
              units, out);
  } else {
    out.push_back({at.shown, value_text(v), unit_of(at, units)});
  }
}

std::vector<Option> point_options(const json& point, const OptionUnits& units) {
  std::vector<Option> out;
  for (const auto& [key, v] : point.items())
    if (key != "axes" && key != "strategies") flatten(v, Place{}.child(key), units, out);
  return out;
}

std::string unit_text(const std::string& unit) { return unit.empty() || unit == "1" ? "" : html_escape(unit); }

HtmlTable run_table(const Manifest& m) {
  HtmlTable t;
  t.css_class = "keys";
  t.header = {"", ""};
  const auto row = [&](const std::string& what, const std::string& value) {
    if (!value.empty()) t.rows.push_back({html_escape(what), html_escape(value)});
  };
  row("experiment", m.experiment);
  if (const auto d = m.config.find("description"); d != m.config.end() && d->is_string()) row("description", *d);
  row("configuration", m.config_file);
  row("command line", m.command_line);
  row("master seed", std::to_string(m.seed));
  row("trials run (reused from the store)", fmt::format("{} ({})", m.trials_run, m.trials_reused));
  row("started, ended (UTC)", fmt::format("{}, {}", m.start_utc, m.end_utc));
  row("wall time", fmt::format("{} s", rounded(m.wall_seconds, 4)));
  row("execution", fmt::format("{} on {} ({} process(es), {} thread(s))", m.execution.kind,
                               fmt::join(m.execution.hosts, ", "), m.execution.processes, m.threads));
  row("CPU", fmt::format("{}, {} logical cores", m.cpu.model, m.cpu.logical_cores));
  row("compiler", m.compiler);
  row("poltrack revision", m.git_revision);
  std::string libraries;
  for (const auto& [name, version] : m.libraries) libraries += (libraries.empty() ? "" : ", ") + name + " " + version;
  row("libraries", libraries);
  for (const std::string& w : m.warnings) row("warning", w);
  return t;
}

// The options whose text is the same at every point, and the paths of the others.
struct Shared {
  std::vector<Option> common;
  std::vector<std::string> varying;
};

Shared shared_options(const std::vector<std::vector<Option>>& points) {
  std::map<std::string, std::set<std::string>> values;
  std::map<std::string, std::size_t> seen;
  std::vector<std::string> order;
  for (const auto& p : points)
    for (const Option& o : p) {
      if (!values.count(o.path)) order.push_back(o.path);
      values[o.path].insert(o.value);
      ++seen[o.path];
    }
  Shared s;
  for (const std::string& path : order) {
    if (values[path].size() == 1 && seen[path] == points.size()) {
      for (const Option& o : points.front())
        if (o.path == path) s.common.push_back(o);
    } else {
      s.varying.push_back(path);
    }
  }
  return s;
}

HtmlTable varying_table(const std::vector<std::vector<Option>>& points, const json& config,
                        const std::vector<std::string>& varying) {
  HtmlTable t;
  t.header = {"point", "variant"};
  std::map<std::string, std::string> unit;
  for (const auto& p : points)
    for (const Option& o : p) unit.emplace(o.path, o.unit);
  for (const std::string& v : varying) {
    const std::string u = unit_text(unit[v]);
    t.header.push_back(html_escape(v) + (u.empty() ? "" : " (" + u + ")"));
  }
  for (std::size_t k = 0; k < points.size(); ++k) {
    std::vector<std::string> row{std::to_string(k), html_escape(config["points"][k].value("variant", ""))};
    for (const std::string& v : varying) {
      const auto it = std::find_if(points[k].begin(), points[k].end(), [&](const Option& o) { return o.path == v; });
      row.push_back(it == points[k].end() ? "—" : html_escape(it->value));
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace

std::string conditions(const Manifest& manifest, const OptionUnits& units) {
  std::string out = "<section id=\"conditions\"><h2>Conditions</h2>\n" + run_table(manifest).html();
  const auto points = manifest.config.find("points");
  if (points == manifest.config.end() || !points->is_array() || points->empty()) return out + "</section>\n";
  std::vector<std::vector<Option>> options;
  for (const json& p : *points) options.push_back(point_options(p, units));
  const Shared s = shared_options(options);
  HtmlTable common;
  common.caption = fmt::format("Options every point shares ({} point(s); values as the run used them)", points->size());
  common.header = {"option", "value", "unit"};
  for (const Option& o : s.common)
    common.rows.push_back({html_escape(o.path), html_escape(o.value), unit_text(o.unit)});
  out += common.html();
  if (!s.varying.empty()) {
    HtmlTable v = varying_table(options, manifest.config, s.varying);
    v.caption = "Options that vary by point";
    out += v.html();
  }
  return out + "</section>\n";
}

namespace {

// A strategy's row: its label in its figure style, kind, oracle or not, and settings.
std::vector<std::string> strategy_row(const json& s, const OptionUnits& units) {
  const bool oracle = s.value("oracle", false);
  std::vector<Option> options;
  json settings = s;
  for (const char* key : {"label", "oracle", "axes"}) settings.erase(key);
  flatten(settings, Place{}, units, options);
  std::string text;
  for (const Option& o : options) {
    if (o.path == "strategy") continue;
    const bool unit = !o.unit.empty() && o.unit != "1";
    text += fmt::format("{}<span class=\"opt\">{} = {}{}</span>", text.empty() ? "" : " ", html_escape(o.path),
                        html_escape(o.value), unit ? " " + html_escape(o.unit) : "");
  }
  return {strategy_cell(s.value("label", ""), oracle), html_escape(s.value("strategy", "")),
          oracle ? "yes (oracle)" : "no", text};
}

}  // namespace

std::string strategies(const Manifest& manifest, const OptionUnits& units) {
  HtmlTable t;
  t.header = {"strategy", "kind", "reads the true state", "settings"};
  std::set<std::string> done;
  const auto points = manifest.config.find("points");
  if (points == manifest.config.end() || !points->is_array()) return "";
  for (const json& p : *points) {
    const auto list = p.find("strategies");
    if (list == p.end() || !list->is_array()) continue;
    for (const json& s : *list) {
      const std::string label = s.value("label", "");
      if (!label.empty() && done.insert(label).second) t.rows.push_back(strategy_row(s, units));
    }
  }
  return "<section id=\"strategies\"><h2>Strategies</h2>\n" + t.html() + "</section>\n";
}

}  // namespace poltrack::render::report
