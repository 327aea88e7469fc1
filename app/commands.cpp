#include "app/commands.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <optional>
#include <ostream>

#include "app/option_units.hpp"
#include "app/starter.hpp"
#include "framework/config/config.hpp"
#include "framework/core/input_file.hpp"
#include "framework/core/stop_signal.hpp"
#include "framework/core/version.hpp"
#include "framework/engine/merge.hpp"
#include "framework/engine/montecarlo.hpp"
#include "framework/engine/results_folder.hpp"
#include "framework/engine/revision.hpp"
#include "framework/engine/run_cost.hpp"
#include "framework/engine/runner.hpp"
#include "framework/engine/store.hpp"
#include "framework/format/manifest.hpp"
#include "framework/format/results_layout.hpp"
#include "framework/loop/environment.hpp"
#include "framework/report/output.hpp"
#include "framework/report/summary.hpp"
#include "render/figures.hpp"
#include "render/gl_context.hpp"

#include <oneapi/tbb/info.h>
#include <oneapi/tbb/task_arena.h>
#include <unistd.h>

namespace poltrack {

int report_error(const std::exception& e, const std::string& context, std::ostream& err) {
  // poltrack's own errors name their file; anything else gets the folder it happened in.
  const bool own = dynamic_cast<const Error*>(&e) != nullptr;
  err << "poltrack: " << (own || context.empty() ? "" : context + ": ") << e.what() << "\n";
  return exit_status(e);
}

namespace {

// A run's outputs from its store: the exports and manifest, one table per point on
// the console (with `done`, the run's own line), and the configuration's figures.
int publish(const std::filesystem::path& dir, const ExperimentConfig& cfg, const Registry& registry, ResultStore& store,
            const RunInfo& info, const RunReport& report, const std::string& done, std::ostream& out,
            std::ostream& err) {
  store.checkpoint_in_background();  // the log into the file while the exports are written
  // The export's parallel statistics use the run's threads, no more.
  ExportResult ex;
  tbb::task_arena(info.threads).execute([&] { ex = export_results(dir, cfg, store, info, report); });
  for (std::size_t p = 0; p < cfg.points.size(); ++p)
    out << summary_table(cfg, ex.points[p], static_cast<std::int32_t>(p)) << "\n";
  out << "  chord = |s_out - target| (1, on the unit Poincaré sphere) of the true output before each action; "
         "means over trials.\n  track p99: 99th percentile over tracking periods; recovery: periods from a target "
         "change to chord < "
      << cfg.recovery.chord[0] << ";\n  vs baseline: paired mean difference of mean chord to '"
      << cfg.points.front().strategy(baseline_of(cfg, 0)).label << "' on the same trials, Wilcoxon signed-rank p.\n";
  out << stop_report(cfg, report);
  out << done;
  if (cfg.render.enabled) {
    RenderCommand render;
    render.results = dir.string();
    render.figures = cfg.render;
    render.nothing_is_error = false;
    render.units = option_units(registry);
    if (const int status = render_command(render, out, err); status != 0) return status;
  }
  return 0;
}

}  // namespace

ExperimentConfig load_run(const RunCommand& cmd, const Registry& registry) {
  const Overrides ov{cmd.trials, cmd.seed};
  ExperimentConfig cfg =
      cmd.document ? parse_experiment(*cmd.document, registry, ov) : load_experiment(cmd.config, registry, ov);
  if (cmd.shard && !parse_shard(*cmd.shard).whole() && cfg.stop.enabled)
    throw Error(ErrorCategory::bad_input,
                fmt::format("{}: its stopping rule decides the trial count from every trial's results, which a "
                            "shard does not see; run it whole (or under mpirun), or without the stop: section",
                            cfg.file));
  if (cmd.strict && !cfg.warnings.empty()) {
    std::string all;
    for (const std::string& w : cfg.warnings) all += w + "\npoltrack: ";
    throw Error(ErrorCategory::bad_input, all + "--strict: the warnings above are errors");
  }
  return cfg;
}

int run_command(const RunCommand& cmd, const Registry& registry, std::ostream& out, std::ostream& err) {
  ExperimentConfig cfg;
  Shard shard;
  try {
    cfg = load_run(cmd, registry);
    if (cmd.shard) shard = parse_shard(*cmd.shard);
  } catch (const std::exception& e) {
    return report_error(e, "", err);
  }
  for (const std::string& w : cfg.warnings) err << "poltrack: warning: " << w << "\n";
  const std::filesystem::path dir =
      cmd.out.empty() ? std::filesystem::path("results") / cfg.experiment : std::filesystem::path(cmd.out);
  RunInfo info;
  info.command_line = cmd.command_line;
  info.shard = shard;
  info.start_utc = utc_now();
  // As many as the run's workers: oneTBB's default respects the process's CPU affinity.
  info.threads = cmd.threads > 0 ? cmd.threads : tbb::info::default_concurrency();
  const auto t0 = std::chrono::steady_clock::now();
  try {
    // From counts alone, before the folder is made or anything is allocated.
    check_cost(cfg, estimate_cost(cfg, info.threads, shard), byte_limits(cfg.limits, dir));
    // Before the folder too: MPI ranks that cannot run the configuration leave nothing.
    const std::unique_ptr<Executor> executor =
        cmd.executor ? cmd.executor(cfg) : std::make_unique<ThreadExecutor>(cmd.threads);
    info.execution = executor->describe();
    const ResultsFolder folder(dir);
    if (cmd.force) folder.clear_results();
    ResultStore store(dir, cfg, false, shard);
    EngineOptions opt;
    opt.threads = cmd.threads;
    opt.shard = shard;
    opt.progress = !cmd.quiet && ::isatty(STDERR_FILENO);
    const RunReport report = run_experiment(cfg, store, dir, opt, *executor, err);
    info.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    info.end_utc = utc_now();
    const std::string done = fmt::format("wrote {}: {} trials run, {} reused from the store ({:.2f} s)\n", dir.string(),
                                         report.computed, report.reused, info.wall_seconds);
    return publish(dir, cfg, registry, store, info, report, done, out, err);
  } catch (const std::exception& e) {
    return report_error(e, dir.string(), err);
  }
  return 0;
}

namespace {

// The configuration the shards ran, read again from the text their store keeps, with
// the trial count and seed they ran with; refused if it no longer gives their identity.
ExperimentConfig stored_configuration(const StoreHeader& h, const ConfigDocument& doc, const Registry& registry) {
  Overrides ov;
  try {
    const nlohmann::json stored = nlohmann::json::parse(h.config_json);
    ov = Overrides{stored.at("trials").get<std::int64_t>(), stored.at("seed").get<std::uint64_t>()};
  } catch (const nlohmann::json::exception&) {
    throw StoreError(fmt::format("{}: the store is corrupt (its configuration)", h.file.string()));
  }
  ExperimentConfig cfg = parse_experiment(doc, registry, ov);
  if (cfg.identity != h.identity)
    throw Error(ErrorCategory::failed_precondition,
                fmt::format("{}: its configuration ({}), read again from the text the store keeps, now gives "
                            "identity {} where the shards ran {}: a file it reads (replay data, a plugin) has "
                            "changed since",
                            h.file.string(), h.config_path, cfg.identity, h.identity));
  if (cfg.normalized.dump() != h.config_json)
    throw Error(ErrorCategory::failed_precondition,
                fmt::format("{}: its configuration ({}), read again from the text the store keeps, now resolves "
                            "to other settings than the shards ran with (a plugin's defaults changed?)",
                            h.file.string(), h.config_path));
  return cfg;
}

}  // namespace

int merge_command(const MergeCommand& cmd, const Registry& registry, std::ostream& out, std::ostream& err) {
  namespace fs = std::filesystem;
  const auto t0 = std::chrono::steady_clock::now();
  ExperimentConfig cfg;
  std::vector<ShardStore> shards;
  const fs::path dir(cmd.out);
  try {
    shards = check_shard_set(std::vector<fs::path>(cmd.shards.begin(), cmd.shards.end()));
    const StoreHeader& h = shards.front().header;
    const ConfigDocument doc = parse_config_document(h.config_text, h.config_path);
    if (cmd.load_plugins) cmd.load_plugins(doc);
    cfg = stored_configuration(h, doc, registry);
    for (const ShardStore& s : shards)
      if (std::error_code ec; fs::equivalent(s.dir, dir, ec))
        throw Error(ErrorCategory::bad_input,
                    fmt::format("--out {} is the folder of {}: the merged run goes to a folder of its own",
                                dir.string(), shard_text(s.header.shard)));
  } catch (const std::exception& e) {
    return report_error(e, "", err);
  }
  RunInfo info;
  info.command_line = cmd.command_line;
  info.start_utc = utc_now();
  info.threads = cmd.threads > 0 ? cmd.threads : tbb::info::default_concurrency();
  ThreadExecutor here(info.threads);
  info.execution = here.describe();
  info.execution.kind = "merge";
  for (const ShardStore& s : shards) info.merged_from.emplace_back(s.dir.string(), s.header.shard);
  try {
    check_cost(cfg, estimate_cost(cfg, info.threads, Shard{}), byte_limits(cfg.limits, dir));
    // Every shard checked before the folder is touched: a refused merge leaves a store
    // already there (even with --force) as it was.
    check_shards(cfg, shards);
    const ResultsFolder folder(dir);
    if (cmd.force)
      folder.clear_results();
    else if (fs::exists(ResultStore::file_in(dir)))
      throw Error(ErrorCategory::failed_precondition,
                  fmt::format("{}: already holds a results store; merge writes a new one: --force replaces it, "
                              "or give another --out",
                              dir.string()));
    std::optional<ResultStore> store;
    RunReport report;
    try {
      store.emplace(dir, cfg, false);
      std::vector<fs::path> traces;  // clear_results below finds them
      report.reused = merge_shards(cfg, shards, *store, dir, traces);
      report.trials.assign(cfg.points.size(), cfg.trials);
      info.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      info.end_utc = utc_now();
      report.seconds = info.wall_seconds;
      const std::string done = fmt::format("wrote {}: {} trials merged from {} shards ({:.2f} s)\n", dir.string(),
                                           report.reused, shards.size(), info.wall_seconds);
      return publish(dir, cfg, registry, *store, info, report, done, out, err);
    } catch (...) {
      // No half-merged store, traces or exports stay behind (a signal included); the
      // error reported is the merge's.
      store.reset();
      try {
        folder.clear_results();
      } catch (const std::exception&) {
      }
      throw;
    }
  } catch (const std::exception& e) {
    return report_error(e, dir.string(), err);
  }
}

FigureOptions folder_figure_options(const std::filesystem::path& dir) {
  FigureOptions figures;
  const std::filesystem::path file = dir / layout::kManifest;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return figures;
  const Manifest manifest = parse_manifest(read_input_file(file, "manifest", std::uintmax_t{1} << 30), file.string());
  const auto section = manifest.config.find("render");
  if (section == manifest.config.end() || !section->is_object()) return figures;
  const Tree tree = tree_from_json(*section);
  const Where where{file.string(), "config.render"};
  figure_schema().apply(entries_of(tree, where), where, Mark{}, figures, "the run's render section", {}, true);
  return figures;
}

int render_command(const RenderCommand& cmd, std::ostream& out, std::ostream& err) {
  render::RenderOptions opt;
  opt.trial = cmd.trial;
  opt.out = cmd.out;
  opt.figures = cmd.figures;
  opt.nothing_is_error = cmd.nothing_is_error;
  opt.units = cmd.units;
  try {
    const auto t0 = std::chrono::steady_clock::now();
    const render::RenderReport report = render::render_results(cmd.results, opt);
    for (const auto& f : report.files) out << "wrote " << f.string() << "\n";
    for (const auto& n : report.notes) out << "note: " << n << "\n";
    if (!report.page.empty()) out << "wrote " << report.page.string() << "\n";
    out << fmt::format("{} figure(s) in {:.2f} s\n", report.files.size(),
                       std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  } catch (const std::exception& e) {
    return report_error(e, "", err);
  }
  return 0;
}

int repair_command(const std::string& dir, std::ostream& out, std::ostream& err) {
  try {
    if (!std::filesystem::is_directory(dir))
      throw Error(
          ErrorCategory::bad_input,
          fmt::format("{}: {}", dir,
                      std::filesystem::exists(dir) ? "not a folder, so no results folder" : "no such results folder"));
    const ResultsFolder folder(dir);  // no run may write while the store is repaired
    throw_if_stopped(fmt::format("{}: nothing was repaired", dir));
    const RepairReport r = repair_results(dir);
    if (r.found.ok()) {
      out << fmt::format("{}: the store passes its checks; nothing to repair\n", dir);
    } else {
      out << fmt::format("{}: {}\n", dir, r.found.describe());
      out << fmt::format(
          "dropped {} trial(s); run the configuration again to recompute them and rewrite the "
          "exports\n",
          r.dropped);
    }
  } catch (const std::exception& e) {
    return report_error(e, dir, err);
  }
  return 0;
}

namespace {

// The widths of the name, unit and default columns over every option listed.
struct ListWidths {
  static constexpr std::size_t kMaxValue = 24;
  std::size_t name = 0, unit = 1, value = 0;
  void fit(const std::vector<ParamInfo>& params) {
    for (const ParamInfo& q : params) {
      name = std::max(name, q.name.size());
      unit = std::max(unit, q.unit.size());
      value = std::clamp(q.default_value.size(), value, kMaxValue);
    }
  }
};

// A default longer than the column (a list of SOPs) puts its meaning on the next line.
void list_params(const std::vector<ParamInfo>& params, const ListWidths& w, std::ostream& out) {
  for (const ParamInfo& q : params) {
    const std::string head =
        fmt::format("      {:<{}}  {:<{}}  default ", q.name, w.name, q.unit.empty() ? "-" : q.unit, w.unit);
    const std::string meaning =
        fmt::format("{} [{}{}]", q.doc, q.type, q.plausible.empty() ? "" : "; plausible " + q.plausible);
    if (q.default_value.size() > w.value)
      out << head << q.default_value << "\n" << std::string(head.size() + w.value + 2, ' ') << meaning << "\n";
    else
      out << head << fmt::format("{:<{}}  ", q.default_value, w.value) << meaning << "\n";
  }
}

template <class Product>
void list_plugins(const PluginRegistry<Product>& reg, const ListWidths& w, std::ostream& out) {
  for (const auto& [name, p] : reg.all()) {
    out << fmt::format("  {}: {}\n", name, p.doc);
    list_params(p.params, w, out);
  }
}

}  // namespace

int init_command(const std::string& file, bool force, const Registry& registry, std::ostream& out) {
  const std::filesystem::path path(file);
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw Error(ErrorCategory::bad_input, fmt::format("{}: is a folder; give a file name", file));
  if (!force && std::filesystem::exists(std::filesystem::symlink_status(path, ec)))
    throw Error(ErrorCategory::failed_precondition,
                fmt::format("{}: already exists; give another file, or --force to replace it", file));
  write_file_atomic(path, starter_experiment(registry));
  out << fmt::format("wrote {}: run it with `poltrack run {} --out DIR`\n", file, file);
  return 0;
}

namespace {

// Each off-screen OpenGL backend of the sphere figures, whether it works here, and the
// one `renderer: auto` takes.
std::string renderers_text() {
  std::string out;
  for (std::size_t k = 0; k < render::kGlBackends.size(); ++k) {
    const auto b = static_cast<render::GlBackend>(k);
    const std::string problem = render::gl_backend_problem(b);
    out += fmt::format("  {} ({}): {}\n", render::kGlBackends[k], render::gl_backend_library(b),
                       problem.empty() ? "works" : "unavailable: " + problem);
  }
  try {
    return out + fmt::format("  renderer: auto takes {}\n", render::name_of(render::choose_gl_backend("auto")));
  } catch (const std::exception& e) {
    return out + "  renderer: auto finds none: sphere figures cannot be drawn (SVG and PDF still can)\n";
  }
}

}  // namespace

std::string version_text() {
  return fmt::format(
      "poltrack {} (plugin ABI {})\ngit revision: {}\ncompiler: {}\nMPI executor: {}\nsphere figures' off-screen "
      "OpenGL:\n{}",
      kVersion, kPluginVersion, git_revision(), compiler_name(),
      POLTRACK_HAVE_MPI ? "built (mpirun -np K poltrack run ...)" : "not built (no MPI found at configure time)",
      renderers_text());
}

int list_command(const Registry& registry, std::ostream& out) {
  ListWidths w;
  const auto fit = [&w](const auto& reg) {
    for (const auto& [name, p] : reg.all()) w.fit(p.params);
  };
  fit(registry.strategies);
  fit(registry.drifts);
  fit(registry.targets);
  fit(registry.calibrations);
  fit(registry.devices);
  const std::vector<OptionSection> sections = framework_sections();
  for (const OptionSection& s : sections) w.fit(s.params);
  out << "experiment file sections (a number with a unit is accepted where an option has one: "
         "1 us, 0.25 deg, 100 krad/s, 10 mV):\n";
  for (const OptionSection& s : sections) {
    out << fmt::format("  {}: {}\n", s.path.empty() ? "(top level)" : s.path, s.doc);
    list_params(s.params, w, out);
  }
  out << "strategies (config: strategies: [{strategy: NAME, label: ..., PARAM: value}]):\n";
  list_plugins(registry.strategies, w, out);
  out << "drift plants (config: scenario.drift: {plant: NAME, PARAM: value}):\n";
  list_plugins(registry.drifts, w, out);
  out << "target schedules (config: scenario.targets: {plant: NAME, PARAM: value}):\n";
  list_plugins(registry.targets, w, out);
  out << "calibrations (config: strategies: [{strategy: NAME, calibration: {method: NAME, PARAM: value}}]):\n";
  list_plugins(registry.calibrations, w, out);
  out << "device models (config: scenario.device: {model: NAME, stages: [...], v_limit: V, PARAM: value}):\n";
  list_plugins(registry.devices, w, out);
  out << "every strategy entry also takes driven_stages: N (the first N stages; by default as many as it drives";
  for (const auto& [name, p] : registry.strategies.all())
    if (p.max_stages > 0) out << fmt::format(", {} at most {}", name, p.max_stages);
  out << ")\n";
  return 0;
}

}  // namespace poltrack
