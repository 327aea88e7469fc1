#include "render/figures.hpp"
#include "framework/core/error.hpp"
#include "framework/core/input_file.hpp"
#include "framework/core/stop_signal.hpp"
#include "framework/core/temp_file.hpp"
#include "framework/format/file_names.hpp"
#include "framework/format/manifest.hpp"
#include "framework/format/results_layout.hpp"
#include "framework/format/trace_path.hpp"

#include <fmt/format.h>

#include <fstream>

#include "render/labels.hpp"
#include "render/sphere_figure.hpp"
#include "render/timeseries.hpp"
#include "render/trace_file.hpp"

namespace poltrack::render {
namespace fs = std::filesystem;

namespace {

Manifest read_manifest(const fs::path& dir) {
  if (!fs::is_directory(dir))
    throw ResultsError(fmt::format("{}: not a results folder ({})", dir.string(),
                                   fs::exists(dir) ? "not a folder" : "no such folder"));
  const fs::path file = dir / layout::kManifest;
  if (!fs::exists(file))
    throw ResultsError(fmt::format("{}: not a results folder (no {})", dir.string(), layout::kManifest));
  const std::string text = read_input_file(file, "manifest", std::uintmax_t{1} << 30);
  try {
    return parse_manifest(text, file.string());
  } catch (const Error& e) {
    throw ResultsError(e.what());  // a malformed results folder, as render reports one
  }
}

// The strategy's switching threshold from the manifest's configuration: none for a
// strategy without one.
std::optional<double> eps_of(const Manifest& manifest, const TracePath& name) {
  const std::optional<ManifestPoint> point = manifest.point(name.point());
  if (!point) return std::nullopt;
  for (const auto& [label, eps] : point->switch_thresholds)
    if (label == name.label || file_safe(label) == name.label) return eps;
  return std::nullopt;
}

}  // namespace

namespace {

using TraceList = std::vector<std::pair<std::string, TracePath>>;

// How each figure kind draws, from the figure options: the one place they become
// render's own options.
struct Drawing {
  SphereView view;
  std::vector<FigureFormat> formats;
  TimeseriesOptions timeseries;
  ComparisonOptions comparison;
  DistributionOptions distributions;
  HeatmapOptions heatmaps;
  TimelineOptions timelines;
  EcdfOptions ecdf;
  SopSpeedOptions speeds;
  AnimationOptions animation;
  explicit Drawing(const FigureOptions& f) : formats(figure_formats_of(f.formats)) {
    view.width = view.height = static_cast<int>(f.size);
    view.azimuth_deg = f.azimuth;
    view.elevation_deg = f.elevation;
    view.point_size = f.point_size;
    view.samples = static_cast<int>(f.samples);
    view.renderer = f.renderer;
    comparison.metrics = distributions.metrics = heatmaps.metrics = f.metrics;
    timeseries.formats = comparison.formats = distributions.formats = heatmaps.formats = timelines.formats =
        ecdf.formats = speeds.formats = formats;
    animation.view = view;
    animation.frames = static_cast<int>(f.frames);
    animation.fps = static_cast<int>(f.fps);
    animation.trail = static_cast<int>(std::min<std::int64_t>(f.trail, 1000000000));
  }
};

// The traces the manifest lists (only trial K's with --trial K) that are in the folder:
// a folder kept or copied without its traces (they can be large) still gets every
// figure its exports give, and a note of those it cannot draw.
TraceList listed_traces(const fs::path& dir, const Manifest& manifest, const RenderOptions& opt, RenderReport& report) {
  TraceList traces;
  std::vector<std::int64_t> traced;
  std::size_t absent = 0;
  for (const std::string& f : manifest.files) {
    const auto name = parse_trace_path(f);
    if (!name) continue;
    std::error_code ec;
    if (!fs::exists(dir / f, ec)) {
      ++absent;
      continue;
    }
    if (std::find(traced.begin(), traced.end(), name->trial) == traced.end()) traced.push_back(name->trial);
    if (!opt.trial || *opt.trial == name->trial) traces.emplace_back(f, *name);
  }
  if (opt.trial && traces.empty()) {
    std::string list;
    for (auto k : traced) list += (list.empty() ? "" : ", ") + std::to_string(k);
    throw ResultsError(fmt::format("{}: no trace of trial {} (traced trials: {})", dir.string(), *opt.trial,
                                   list.empty() ? "none" : list));
  }
  if (absent > 0)
    report.notes.push_back(
        fmt::format("{} of the traces the manifest lists are not in {}: the figures drawn from "
                    "them (spheres, time series, SOP speeds, timelines) are not redrawn",
                    absent, dir.string()));
  return traces;
}

TraceFile load_trace(const fs::path& file) {
  try {
    return read_trace(file);
  } catch (const Error&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw ResultsError(e.what());
  }
}

void draw_trace(const TraceFile& t, const TracePath& name, const Manifest& manifest, const FigureOptions& opt,
                const Drawing& how, const fs::path& out, RenderReport& report) {
  // Safe names whatever folder the trace is in (older folders kept the label as it is).
  const std::string stem =
      fmt::format("{}-{}-trial{}", file_safe(name.point_folder), file_safe(name.label), name.trial);
  const std::vector<std::string> title = trial_title(manifest, name.point(), name.label, name.trial);
  if (opt.sphere) {
    // Targets are few and the figure is about them: black rings around the outputs held there.
    PointSet in{t.s_in, kInputSopColor, true, 1.0, false};
    PointSet target{t.target, kTargetColor, false, 4.0, true};
    PointSet output{t.s_out, kOutputSopColor, false, 1.0, false};
    SphereCaption caption{title, trial_legend(), {}};
    const auto files =
        write_sphere_figure(how.view, {in, output, target}, caption, how.formats, out / fmt::format("sphere-{}", stem));
    report.files.insert(report.files.end(), files.begin(), files.end());
  }
  if (opt.timeseries) {
    TimeseriesOptions ts = how.timeseries;
    ts.eps = eps_of(manifest, name);
    ts.subtitle = title;
    const auto files = render_timeseries(t, ts, out / fmt::format("timeseries-{}", stem));
    report.files.insert(report.files.end(), files.begin(), files.end());
  }
  if (opt.animation) {
    const fs::path file = out / fmt::format("animation-{}.mp4", stem);
    AnimationOptions animation = how.animation;
    animation.caption = {title, trial_legend(), {}};
    render_animation(t, animation, file);
    report.files.push_back(file);
  }
}

// A malformed export is a malformed results folder; poltrack's own errors (bad options) pass.
template <class Draw>
std::vector<fs::path> from_exports(Draw draw) {
  try {
    return draw();
  } catch (const Error&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw ResultsError(e.what());
  }
}

// The SOP speeds over every traced trial: one figure for the folder, not one per trace.
void draw_speeds(const fs::path& dir, const Manifest& manifest, const TraceList& traces, const Drawing& how,
                 const fs::path& out, RenderReport& report) {
  if (traces.empty()) {
    report.notes.push_back("the run wrote no traces: no SOP-speed figure");
    return;
  }
  std::vector<std::pair<std::string, std::string>> list;
  for (const auto& [rel, name] : traces) list.emplace_back(rel, name.point_folder);
  const auto files = from_exports([&] { return render_sop_speeds(dir, manifest, list, how.speeds, out); });
  report.files.insert(report.files.end(), files.begin(), files.end());
}

// The comparison, ECDF and SOP-speed figures (--trial K asks for that trial's figures only).
void draw_exports(const fs::path& dir, const Manifest& manifest, const TraceList& traces, const FigureOptions& opt,
                  const Drawing& how, const fs::path& out, RenderReport& report) {
  if (opt.comparison) {
    if (!manifest.lists(layout::file_of(layout::Export::summary))) {
      report.notes.push_back(
          fmt::format("the manifest lists no {}: no comparison figure", layout::file_of(layout::Export::summary)));
    } else {
      const auto files = from_exports([&] { return render_comparisons(dir, manifest, how.comparison, out); });
      if (files.empty()) report.notes.push_back("no sweep axis has two or more values: no comparison figure");
      report.files.insert(report.files.end(), files.begin(), files.end());
    }
  }
  if (opt.heatmaps && manifest.lists(layout::file_of(layout::Export::summary))) {
    const auto files = from_exports([&] { return render_heatmaps(dir, manifest, how.heatmaps, out); });
    report.files.insert(report.files.end(), files.begin(), files.end());
  }
  if (opt.distributions) {
    if (!manifest.lists(layout::file_of(layout::Export::trials))) {
      report.notes.push_back(
          fmt::format("the manifest lists no {}: no distribution figure", layout::file_of(layout::Export::trials)));
    } else {
      const auto files = from_exports([&] { return render_distributions(dir, manifest, how.distributions, out); });
      report.files.insert(report.files.end(), files.begin(), files.end());
    }
  }
  if (opt.ecdf) {
    if (!manifest.lists(layout::file_of(layout::Export::recovery))) {
      report.notes.push_back(fmt::format("the folder has no {} (written by an older poltrack): no recovery ECDF",
                                         layout::file_of(layout::Export::recovery)));
    } else {
      const auto files = from_exports([&] { return render_ecdfs(dir, manifest, how.ecdf, out); });
      if (files.empty()) report.notes.push_back("no target changes: no recovery ECDF");
      report.files.insert(report.files.end(), files.begin(), files.end());
    }
    // Transients are a drift's own events: only runs that had some get their figures.
    if (manifest.lists(layout::file_of(layout::Export::transient_recovery))) {
      EcdfOptions transient = how.ecdf;
      transient.transients = true;
      const auto files = from_exports([&] { return render_ecdfs(dir, manifest, transient, out); });
      report.files.insert(report.files.end(), files.begin(), files.end());
    }
  }
  if (opt.speeds) draw_speeds(dir, manifest, traces, how, out, report);
  if (opt.timelines) {
    const auto files = from_exports([&] { return render_timelines(dir, manifest, traces, how.timelines, out); });
    report.files.insert(report.files.end(), files.begin(), files.end());
  }
}

// Moves the staged figures into `out`, each replacing its previous version at once.
void publish(const fs::path& stage, const fs::path& out, RenderReport& report) {
  for (fs::path& f : report.files) {
    const fs::path dest = out / f.filename();
    std::error_code ec;
    fs::rename(f, dest, ec);
    if (ec)
      throw Error(ErrorCategory::internal, fmt::format("{}: cannot write the figure: {}", dest.string(), ec.message()));
    f = dest;
  }
  std::error_code ec;
  fs::remove_all(stage, ec);
}

}  // namespace

RenderReport render_results(const fs::path& dir, const RenderOptions& opt) {
  const Manifest manifest = read_manifest(dir);
  RenderReport report;
  const TraceList traces = listed_traces(dir, manifest, opt, report);
  const FigureOptions& fig = opt.figures;
  const Drawing how(fig);
  const bool per_trace = fig.sphere || fig.timeseries || fig.animation;
  const std::string no_traces =
      fmt::format("{}: the run wrote no traces (give `traces: [K]` in the config)", dir.string());
  if (per_trace && traces.empty()) report.notes.push_back(no_traces + ": no sphere, time-series or animation");
  // Every trace is read and checked before anything is drawn.
  if (per_trace)
    for (const auto& [rel, name] : traces) load_trace(dir / rel);
  // Drawn into a temporary folder and moved into place at the end: a failure
  // half-way leaves the previous figures as they were and no new ones.
  const fs::path out = opt.out.empty() ? dir / layout::kFigures : opt.out;
  const bool made_out = !fs::exists(out);
  fs::create_directories(out);
  const fs::path stage = temp_path_for(out / "render");
  fs::create_directories(stage);
  try {
    const std::string stopped = fmt::format("no figure of {} was changed", dir.string());
    if (per_trace)
      for (const auto& [rel, name] : traces) {
        throw_if_stopped(stopped);
        draw_trace(load_trace(dir / rel), name, manifest, fig, how, stage, report);
      }
    throw_if_stopped(stopped);
    if (!opt.trial) draw_exports(dir, manifest, traces, fig, how, stage, report);
    throw_if_stopped(stopped);
    if (report.files.empty() && opt.nothing_is_error) {
      if (per_trace && traces.empty()) throw ResultsError(no_traces);
      throw ResultsError(
          fmt::format("{}: nothing to draw ({})", dir.string(),
                      report.notes.empty() ? "every figure type is switched off" : report.notes.front()));
    }
    publish(stage, out, report);
    if (fig.report && !opt.trial) {
      report.page = (opt.out.empty() ? dir : opt.out) / layout::kReport;
      from_exports([&] {
        write_report(dir, manifest, out, report.page, ReportOptions{fig.metrics, opt.units});
        return std::vector<fs::path>{};
      });
    }
  } catch (...) {
    std::error_code ec;
    fs::remove_all(stage, ec);
    if (made_out) fs::remove(out, ec);  // only while empty
    throw;
  }
  return report;
}

}  // namespace poltrack::render
