#include "figures.hpp"

#include <fmt/format.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "timeseries.hpp"
#include "trace_file.hpp"

namespace poltrack::render {
namespace fs = std::filesystem;

namespace {

nlohmann::json read_manifest(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw ResultsError(fmt::format("{}: not a results folder (no such folder)", dir.string()));
  const fs::path file = dir / "manifest.json";
  std::ifstream in(file);
  if (!in) throw ResultsError(fmt::format("{}: not a results folder (no manifest.json)", dir.string()));
  try {
    nlohmann::json j = nlohmann::json::parse(in);
    if (!j.is_object() || !j.contains("files") || !j["files"].is_array())
      throw ResultsError(fmt::format("{}: not a poltrack manifest (no list of files)", file.string()));
    return j;
  } catch (const nlohmann::json::exception& e) {
    throw ResultsError(fmt::format("{}: corrupt manifest: {}", file.string(), e.what()));
  }
}

// "traces/<point>-<variant>/<label>/trial_<k>.csv" -> its parts.
struct TraceName {
  std::string point_variant, label;
  std::int64_t trial = -1;
};

std::optional<TraceName> parse_trace_name(const std::string& rel) {
  const fs::path p(rel);
  auto it = p.begin();
  if (it == p.end() || *it != "traces") return std::nullopt;
  std::vector<std::string> parts;
  for (++it; it != p.end(); ++it) parts.push_back(it->string());
  if (parts.size() != 3) return std::nullopt;
  const std::string& f = parts[2];
  if (f.rfind("trial_", 0) != 0 || f.size() < 11 || f.substr(f.size() - 4) != ".csv") return std::nullopt;
  TraceName n{parts[0], parts[1], -1};
  try {
    n.trial = std::stoll(f.substr(6, f.size() - 10));
  } catch (...) {
    return std::nullopt;
  }
  return n;
}

// The strategy's switching threshold from the manifest's configuration (0.1, the
// paper's, when the strategy has none).
double eps_of(const nlohmann::json& manifest, const TraceName& name) {
  try {
    const std::int64_t point = std::stoll(name.point_variant.substr(0, name.point_variant.find('-')));
    for (const auto& s : manifest.at("config").at("points").at(static_cast<std::size_t>(point)).at("strategies"))
      if (s.at("label") == name.label && s.contains("eps") && s["eps"].is_number() && s["eps"].get<double>() > 0)
        return s["eps"].get<double>();
  } catch (...) {
  }
  return 0.1;
}

}  // namespace

std::vector<fs::path> render_results(const fs::path& dir, const RenderOptions& opt) {
  const nlohmann::json manifest = read_manifest(dir);
  std::vector<std::pair<std::string, TraceName>> traces;
  std::vector<std::int64_t> traced;
  for (const auto& f : manifest["files"]) {
    if (!f.is_string()) continue;
    const auto name = parse_trace_name(f.get<std::string>());
    if (!name) continue;
    if (std::find(traced.begin(), traced.end(), name->trial) == traced.end()) traced.push_back(name->trial);
    if (!opt.trial || *opt.trial == name->trial) traces.emplace_back(f.get<std::string>(), *name);
  }
  if (traces.empty()) {
    std::string list;
    for (auto k : traced) list += (list.empty() ? "" : ", ") + std::to_string(k);
    throw ResultsError(opt.trial ? fmt::format("{}: no trace of trial {} (traced trials: {})", dir.string(), *opt.trial,
                                               list.empty() ? "none" : list)
                                 : fmt::format("{}: the run wrote no traces (give `traces: [K]` in the config)", dir.string()));
  }
  const fs::path out = opt.out.empty() ? dir / "figures" : opt.out;
  std::vector<fs::path> written;
  for (const auto& [rel, name] : traces) {
    TraceFile t;
    try {
      t = read_trace(dir / rel);
    } catch (const std::runtime_error& e) {
      throw ResultsError(e.what());
    }
    fs::create_directories(out);
    if (opt.sphere) {
      // Targets are few and the figure is about them: bigger markers, drawn under the outputs.
      PointSet in{t.s_in, {0, 160, 0}, true, 1.0};
      PointSet target{t.target, {0, 0, 0}, false, 2.2};
      PointSet output{t.s_out, {220, 0, 0}, false, 1.0};
      const Image img = render_sphere(opt.view, {in, output, target});
      const fs::path file = out / fmt::format("sphere-{}-{}-trial{}.png", name.point_variant, name.label, name.trial);
      write_png(file, img);
      written.push_back(file);
    }
    if (opt.timeseries) {
      const fs::path file = out / fmt::format("timeseries-{}-{}-trial{}.png", name.point_variant, name.label, name.trial);
      render_timeseries(t, eps_of(manifest, name), file, opt.timeseries_width, opt.timeseries_height);
      written.push_back(file);
    }
  }
  return written;
}

}  // namespace poltrack::render
