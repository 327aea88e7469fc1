#include "framework/config/config.hpp"

#include "framework/config/framework_schemas.hpp"
#include "framework/config/tree_json.hpp"
#include "framework/config/units.hpp"
#include "framework/config/yaml_tree.hpp"
#include "framework/core/fnv1a.hpp"
#include "framework/core/input_file.hpp"
#include "framework/core/utf8.hpp"
#include "framework/format/file_names.hpp"
#include "framework/loop/metrics.hpp"
#include "framework/loop/stage_properties.hpp"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace poltrack {

namespace {

// Labels and variant names become file names and CSV fields.
constexpr std::string_view kNameRule = "a name may only hold letters, digits and '_', '-', '.', '+', '=', '[', ']'";
bool valid_name(const std::string& n) {
  if (n.empty() || n.size() > 100 || n.find_first_not_of('.') == std::string::npos) return false;
  for (char c : n)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || std::string_view("_-.+=[]").find(c) != std::string_view::npos))
      return false;
  return true;
}

struct Section {
  Entries entries;
  Mark mark = Mark{};
  bool present = false;
};

Section section_of(const Tree& n, const Where& w) {
  Section s;
  if (!n.defined()) return s;
  s.entries = entries_of(n, w);
  s.mark = n.mark();
  s.present = true;
  return s;
}

Section overlay_section(const Section& base, const Section& patch) {
  if (!patch.present) return base;
  if (!base.present) return patch;
  return {overlay(base.entries, patch.entries), patch.mark, true};
}

// A plugin section: `key: name` picks the plugin; the other keys are its parameters.
// A variant naming another plugin starts from that plugin's defaults.
Section overlay_plugin(const Section& base, const Section& patch, std::string_view key) {
  if (patch.present && base.present) {
    const Tree* a = find_entry(base.entries, key);
    const Tree* b = find_entry(patch.entries, key);
    if (a && b && a->is_scalar() && b->is_scalar() && a->text() != b->text()) return patch;
  }
  return overlay_section(base, patch);
}

template <class Product>
Built<Product> build_plugin(const Section& s, std::string_view key, const PluginRegistry<Product>& reg, const Where& w,
                            std::string& name_out) {
  if (!s.present) w.fail(s.mark, fmt::format("missing required section (give '{}: NAME')", key));
  const Tree* name = find_entry(s.entries, key);
  if (!name) w.child(key).fail(s.mark, fmt::format("missing required key; valid: {}", join_names(reg.names())));
  name_out = parse_text(*name, w.child(key));
  const Plugin<Product>& plugin = reg.find(name_out, w.child(key), *name);
  Entries params;
  for (const auto& e : s.entries)
    if (e.first.text() != key) params.push_back(e);
  return plugin.build(params, w, s.mark);
}

// A stage whose draw could reach |v_pi| or |v0| < 1e-3 V has no inverse: refused.
void check_spread(const DeviceOptions& d, const Where& w, const Mark& at) {
  for (std::size_t k = 0; k < d.stages.size(); ++k) {
    const StageParams& p = d.stages[k];
    for (const auto& [name, v, half] : {std::tuple{"v_pi", p.v_pi, d.spread.v_pi}, std::tuple{"v0", p.v0, d.spread.v0}})
      if (std::abs(v) - half < 1e-3)
        w.child(name).fail(at, fmt::format("stage {} has {} = {} V: a spread of {} V could draw |{}| < 1e-3 V", k + 1,
                                           name, v, half, name));
  }
}

// The device section: the module (stages, spread, initial and device_schema's keys) and its model
// (`model: NAME`, default linbo3, with the model's parameters beside them).
DeviceOptions parse_device(const Section& s, const Where& w, const Registry& reg, ScenarioSpec& out) {
  DeviceOptions d;
  const std::vector<std::string> own{"stages", "initial", "spread", "model"};
  const Tree* model = s.present ? find_entry(s.entries, "model") : nullptr;
  out.device_model_name = model ? parse_text(*model, w.child("model")) : "linbo3";
  const Plugin<DeviceModel>& plugin =
      reg.devices.find(out.device_model_name, w.child("model"), model ? *model : Tree{});
  Entries scalars, params;
  const std::vector<std::string> module = device_schema().names();
  auto in = [](const std::vector<std::string>& names, const std::string& n) {
    return std::find(names.begin(), names.end(), n) != names.end();
  };
  for (const auto& e : s.entries) {
    if (in(own, e.first.text())) continue;
    (in(module, e.first.text()) ? scalars : params).push_back(e);
  }
  std::vector<std::string> known = module;
  known.insert(known.end(), own.begin(), own.end());
  for (const ParamInfo& p : plugin.params) known.push_back(p.name);
  if (s.present) check_keys(s.entries, known, w, "device");
  out.device_model = plugin.build(params, w, s.mark);
  if (!s.present) return d;
  device_schema().apply(scalars, w, s.mark, d, "device");
  if (const Tree* st = find_entry(s.entries, "stages")) {
    const Where ws = w.child("stages");
    if (!st->is_sequence() || st->size() == 0 || st->size() > static_cast<std::size_t>(kMaxStages))
      ws.fail(*st, fmt::format("expected a list of 1 to {} stages", kMaxStages));
    d.stages.clear();
    for (std::size_t i = 0; i < st->size(); ++i) {
      const Tree n = (*st)[i];
      StageParams p;
      stage_schema().apply(entries_of(n, ws.index(i)), ws.index(i), n.mark(), p, "a stage");
      d.stages.push_back(p);
    }
  }
  if (const Tree* sp = find_entry(s.entries, "spread")) {
    spread_schema().apply(entries_of(*sp, w.child("spread")), w.child("spread"), sp->mark(), d.spread, "spread");
    check_spread(d, w.child("spread"), sp->mark());
  }
  if (const Tree* v = find_entry(s.entries, "initial")) {
    d.initial = parse_numbers(*v, w.child("initial"), any_finite());
    if (d.initial.size() != 2 * d.stages.size())
      w.child("initial").fail(
          *v, fmt::format("expected {} voltages (Va, Vc per stage), got {}", 2 * d.stages.size(), d.initial.size()));
    for (double x : d.initial)
      if (std::abs(x) > d.v_limit)
        w.child("initial").fail(*v, fmt::format("voltage {} V is beyond v_limit {} V", x, d.v_limit));
  }
  return d;
}

struct RawScenario {
  std::optional<Tree> start_sop;
  Section drift, targets, device, polarimeter, calibration;
  Mark mark = Mark{};
};

RawScenario raw_scenario(const Tree& n, const Where& w) {
  RawScenario r;
  if (!n.defined()) return r;
  r.mark = n.mark();
  const Entries e = entries_of(n, w);
  check_keys(e, {"start_sop", "drift", "targets", "device", "polarimeter", "calibration"}, w, "scenario");
  if (const Tree* x = find_entry(e, "start_sop")) r.start_sop = *x;
  auto sec = [&](std::string_view key) {
    const Tree* x = find_entry(e, key);
    return x ? section_of(*x, w.child(key)) : Section{};
  };
  r.drift = sec("drift");
  r.targets = sec("targets");
  r.device = sec("device");
  r.polarimeter = sec("polarimeter");
  r.calibration = sec("calibration");
  return r;
}

RawScenario overlay_scenario(const RawScenario& base, const RawScenario& patch) {
  RawScenario r = base;
  if (patch.start_sop) r.start_sop = patch.start_sop;
  r.drift = overlay_plugin(base.drift, patch.drift, "plant");
  r.targets = overlay_plugin(base.targets, patch.targets, "plant");
  r.device = overlay_section(base.device, patch.device);
  r.polarimeter = overlay_section(base.polarimeter, patch.polarimeter);
  r.calibration = overlay_section(base.calibration, patch.calibration);
  return r;
}

// An error-free calibration (error_sd 0) that estimates v_pi or v0 as (nearly) zero
// gives the strategies a device without inverse: refused here, where it is certain.
void check_calibration(const ScenarioSpec& s, const Mark& at, const Where& w) {
  if (s.calibration.error_sd != 0.0) return;
  for (std::size_t k = 0; k < s.device.stages.size(); ++k) {
    const StageParams& p = s.device.stages[k];
    for (const auto& [name, v] : {std::pair{"v_pi", p.v_pi}, std::pair{"v0", p.v0}})
      if (std::abs(v + s.calibration.error_mean) < 1e-3)
        w.child("error_mean")
            .fail(at, fmt::format("with error_sd 0 the estimated {} of stage {} is {} + {} = {} V: a strategy needs "
                                  "|{}| >= 1e-3 V",
                                  name, k + 1, v, s.calibration.error_mean, v + s.calibration.error_mean, name));
  }
}

// Builds a scenario. With `partial`, plugin sections that do not name their plant
// are skipped instead of required: that checks a base scenario that variants
// complete, at the base's own key paths.
ScenarioSpec build_scenario(const RawScenario& r, const Mark& where_mark, const Where& w, const Registry& reg,
                            bool partial = false) {
  ScenarioSpec s;
  if (r.start_sop) s.start_sop = parse_sop(*r.start_sop, w.child("start_sop"));
  Section drift = r.drift, targets = r.targets;
  if (!drift.present) drift.mark = where_mark;
  if (!targets.present) targets.mark = where_mark;
  auto named = [](const Section& x) { return x.present && find_entry(x.entries, "plant"); };
  if (!partial || named(drift)) s.drift = build_plugin(drift, "plant", reg.drifts, w.child("drift"), s.drift_name);
  if (!partial || named(targets))
    s.targets = build_plugin(targets, "plant", reg.targets, w.child("targets"), s.targets_name);
  s.device = parse_device(r.device, w.child("device"), reg, s);
  s.device_properties = drawn_stage_properties(s.device);
  if (r.polarimeter.present)
    polarimeter_schema().apply(r.polarimeter.entries, w.child("polarimeter"), r.polarimeter.mark, s.polarimeter,
                               "polarimeter");
  if (r.calibration.present)
    calibration_schema().apply(r.calibration.entries, w.child("calibration"), r.calibration.mark, s.calibration,
                               "calibration");
  check_calibration(s, r.calibration.present ? r.calibration.mark : where_mark, w.child("calibration"));
  return s;
}

// How many stages a strategy drives on a device of `stages` stages.
void resolve_driven_stages(StrategySpec& st, int stages) {
  if (st.driven_requested > stages)
    st.driven_where.fail(st.driven_mark, fmt::format("{} stage{} to drive, but the device has {}", st.driven_requested,
                                                     st.driven_requested == 1 ? "" : "s", stages));
  st.driven_stages = st.driven_requested > 0 ? st.driven_requested
                     : st.max_stages > 0     ? std::min(st.max_stages, stages)
                                             : stages;
}

// A strategy's `calibration:` section (`method: NAME` and its parameters); without one, `none`.
Built<Calibration> build_calibration(const std::optional<Tree>& node, const Where& w, const Registry& reg,
                                     std::string& name) {
  if (!node) {
    name = "none";
    return reg.calibrations.build(name, Tree{}, w);
  }
  Built<Calibration> b = build_plugin(section_of(*node, w), "method", reg.calibrations, w, name);
  return b;
}

// One strategy entry, parsed with whatever sweep context `wi` carries.
// `label_node` is a copy of the entry's label (the entries are this function's own).
StrategySpec build_strategy(const Tree& item, const Where& wi, const Registry& reg, std::optional<Tree>& label_node) {
  const Entries e = entries_of(item, wi);
  const Tree* name = find_entry(e, "strategy");
  if (!name)
    wi.child("strategy").fail(item, fmt::format("missing required key; valid: {}", join_names(reg.strategies.names())));
  StrategySpec spec;
  spec.name = parse_text(*name, wi.child("strategy"));
  const Plugin<Strategy>& plugin = reg.strategies.find(spec.name, wi.child("strategy"), *name);
  Entries params;
  label_node.reset();
  std::optional<Tree> calibration;
  for (const auto& kv : e) {
    if (kv.first.text() == "strategy") continue;
    if (kv.first.text() == "label") {
      label_node = kv.second;
      continue;
    }
    if (kv.first.text() == "calibration") {
      calibration = kv.second;
      continue;
    }
    if (kv.first.text() == "driven_stages") {
      const Where wd = Where{wi.file, wi.path}.child("driven_stages");
      spec.driven_requested = static_cast<int>(parse_integer(kv.second, wd, between(1, kMaxStages)));
      if (plugin.max_stages > 0 && spec.driven_requested > plugin.max_stages)
        wd.fail(kv.second, fmt::format("the strategy '{}' drives at most {} stage{}", spec.name, plugin.max_stages,
                                       plugin.max_stages == 1 ? "" : "s"));
      spec.driven_where = wd;
      spec.driven_mark = kv.second.mark();
      continue;
    }
    params.push_back(kv);
  }
  spec.max_stages = plugin.max_stages;
  spec.built = plugin.build(params, wi, item.mark());
  spec.calibration = build_calibration(calibration, wi.child("calibration"), reg, spec.calibration_name);
  if (label_node) {
    spec.label = parse_text(*label_node, Where{wi.file, wi.path}.child("label"));
    if (!valid_name(spec.label)) wi.child("label").fail(*label_node, fmt::format("'{}': {}", spec.label, kNameRule));
  } else {
    spec.label = spec.name + (spec.built.oracle && spec.name != "oracle" ? "[oracle]" : "");
  }
  return spec;
}

// The strategy list, each entry multiplied out over its own parameter sweeps.
std::vector<StrategySpec> build_strategies(const Tree& n, const Where& w, const Registry& reg,
                                           std::vector<std::string>& axis_names,
                                           std::map<std::string, ExperimentConfig::AxisInfo>& axis_info) {
  if (!n.is_sequence() || n.size() == 0)
    w.fail(n, fmt::format("expected a non-empty list of strategies; valid: {}", join_names(reg.strategies.names())));
  std::vector<StrategySpec> out;
  std::set<std::string> labels;
  std::map<std::string, std::string> file_names;  // file_safe(label) -> label
  for (std::size_t i = 0; i < n.size(); ++i) {
    const Tree& item = n[i];
    SweepContext sweep;
    const Where wi = w.index(i).with_sweep(&sweep);
    std::optional<Tree> label_node;
    const StrategySpec first = build_strategy(item, wi, reg, label_node);
    const std::string base = label_node ? first.label : first.name;
    std::vector<std::string> params, names;
    for (const SweepAxis& a : sweep.axes()) {
      params.push_back(a.path.substr(wi.path.size() + 1));
      names.push_back(base + "." + params.back());
      axis_info[names.back()] = {a.unit, a.scale};
    }
    const std::size_t combos = sweep.combinations();
    if (combos > kMaxStrategies || out.size() + combos > kMaxStrategies)
      wi.fail(sweep.axes().front().mark,
              fmt::format("the strategy sweeps make {} strategies: at most {} are supported",
                          combos == SIZE_MAX ? std::string("more than 2^64") : std::to_string(out.size() + combos),
                          kMaxStrategies));
    for (std::size_t k = 0; k < combos; ++k) {
      StrategySpec spec = first;
      if (!sweep.axes().empty()) {
        const std::vector<std::size_t> c = sweep.combination(k);
        sweep.assign(c);
        spec = build_strategy(item, wi, reg, label_node);
        for (std::size_t a = 0; a < c.size(); ++a) {
          const std::string& v = sweep.axes()[a].texts[c[a]];
          spec.axes.push_back({names[a], v});
          spec.label += "[" + params[a] + "=" + v + "]";
        }
      }
      if (!valid_name(spec.label))
        wi.fail(item, fmt::format("the strategy label '{}' made from the sweep values is not valid: {}", spec.label,
                                  kNameRule));
      if (!labels.insert(spec.label).second)
        wi.child("label").fail(
            label_node ? *label_node : item,
            fmt::format("label '{}' is used twice; give each strategy a distinct 'label'", spec.label));
      if (const auto [f, fresh] = file_names.emplace(file_safe(spec.label), spec.label); !fresh)
        wi.child("label").fail(label_node ? *label_node : item,
                               fmt::format("labels '{}' and '{}' have the same file name '{}' (format/file_names.hpp); "
                                           "give one another 'label'",
                                           f->second, spec.label, f->first));
      out.push_back(std::move(spec));
    }
    for (const auto& nm : names)
      if (std::find(axis_names.begin(), axis_names.end(), nm) == axis_names.end()) axis_names.push_back(nm);
  }
  return out;
}

// "variants[1].scenario.drift.speed" -> "drift.speed"; top-level keys keep their name.
std::string scenario_axis_name(const std::string& path) {
  const auto pos = path.rfind("scenario.");
  return pos == std::string::npos ? path : path.substr(pos + 9);
}

// The sweep points of one variant: every combination of its scenario and clock axes.
void build_points(const std::string& variant, const std::string& description, const Entries& top, const Mark& top_mark,
                  const RawScenario& raw, const Mark& scen_mark, const Where& scen_where,
                  const std::vector<StrategySpec>& strategies, const Registry& reg, ExperimentConfig& cfg) {
  SweepContext sweep;
  const Where wt = Where{scen_where.file, ""}.with_sweep(&sweep);
  const Where ws = scen_where.with_sweep(&sweep);
  auto build = [&](SweepPoint& p) {
    ClockOptions clock;
    clock_schema().apply(top, wt, top_mark, clock, "the experiment", top_level_keys());
    p.clock.periods = clock.periods;
    p.clock.period_s = clock.period;
    const ConfigWarnings::PeriodScope period(clock.period);
    p.scenario = build_scenario(raw, scen_mark, ws, reg);
    if (p.scenario.polarimeter.window > 0.0 && cfg.hold_intervals == 0) {
      const Tree* given = raw.polarimeter.present ? find_entry(raw.polarimeter.entries, "window") : nullptr;
      ws.child("polarimeter")
          .child("window")
          .fail(given ? given->mark() : scen_mark,
                "an integrating polarimeter reads the output's path through the period: it needs hold_intervals > 0");
    }
  };
  SweepPoint first;
  build(first);
  // Counted before any point is built: a sweep too large is refused, not attempted.
  const std::size_t n = sweep.combinations();
  std::size_t cells = 0;
  for (const SweepPoint& p : cfg.points) cells += p.strategies.size();
  const auto count = [](std::size_t k) { return k == SIZE_MAX ? std::string("more than 2^64") : std::to_string(k); };
  const Mark at = sweep.axes().empty() ? top_mark : sweep.axes().front().mark;
  if (n > kMaxSweepPoints || cfg.points.size() + n > kMaxSweepPoints)
    Where{scen_where.file, ""}.fail(at, fmt::format("the sweeps make {} points{}: at most {} are supported", count(n),
                                                    cfg.points.empty() ? "" : " more", kMaxSweepPoints));
  if (n > (kMaxCells - cells) / std::max<std::size_t>(1, strategies.size()))
    Where{scen_where.file, ""}.fail(
        at, fmt::format("{} points x {} strategies{}: at most {} (point, strategy) pairs are supported", count(n),
                        strategies.size(), cells == 0 ? "" : fmt::format(" after {} more", cells), kMaxCells));
  for (std::size_t k = 0; k < n; ++k) {
    SweepPoint p;
    if (sweep.axes().empty()) {
      p = first;
    } else {
      const std::vector<std::size_t> c = sweep.combination(k);
      sweep.assign(c);
      build(p);
      for (std::size_t a = 0; a < c.size(); ++a) {
        const SweepAxis& ax = sweep.axes()[a];
        p.axes.push_back({scenario_axis_name(ax.path), ax.texts[c[a]]});
        cfg.axis_info[p.axes.back().axis] = {ax.unit, ax.scale};
      }
    }
    p.variant = variant;
    p.description = description;
    p.strategies = strategies;
    for (StrategySpec& st : p.strategies) resolve_driven_stages(st, static_cast<int>(p.scenario.device.stages.size()));
    for (StrategySpec& st : p.strategies)
      if (st.calibration_name != "none")
        for (PropertyInfo& i : calibration_error_properties(p.scenario.device.stages.size()))
          st.calibration.properties.push_back(std::move(i));
    for (const auto& av : p.axes)
      if (std::find(cfg.axis_names.begin(), cfg.axis_names.end(), av.axis) == cfg.axis_names.end())
        cfg.axis_names.push_back(av.axis);
    cfg.points.push_back(std::move(p));
  }
}

}  // namespace

namespace {

// The parts of one experiment file, read in the order their errors are reported.
class ExperimentReader {
 public:
  ExperimentReader(const std::string& file, const Tree& doc, const Registry& reg)
      : root_{file, ""}, doc_(doc), e_(entries_of(doc, root_)), reg_(reg) {}

  ExperimentConfig read(const Overrides& ov) {
    cfg_.file = root_.file;
    read_top(ov);
    read_traces();
    read_plugins();
    read_recovery();
    read_sections();
    check_stop_metric();
    read_points();
    check_figure_metrics();  // they may name the plugins' properties: after the points
    check_baseline();
    if (cfg_.stop.enabled && cfg_.stop.max_trials < cfg_.trials)
      root_.child("stop")
          .child("max_trials")
          .fail(*find_entry(e_, "stop"), fmt::format("must be >= trials ({})", cfg_.trials));
    normalize(cfg_);
    return std::move(cfg_);
  }

 private:
  void read_top(const Overrides& ov) {
    TopOptions top;
    top_schema().apply(e_, root_, doc_.mark(), top, "the experiment", top_level_keys());
    if (ov.trials || ov.seed) {
      // Command-line values go through the same schema as the file's.
      Tree given = Tree::mapping();
      if (ov.trials) given.add("trials", Tree::integer(*ov.trials));
      if (ov.seed) given.add("seed", Tree::integer(static_cast<std::int64_t>(*ov.seed)));
      const Where cli{"command line", ""};
      top_schema().apply(entries_of(given, cli), cli, Mark{}, top, "the command line", {}, true);
    }
    cfg_.experiment = top.experiment;
    cfg_.description = top.description;
    cfg_.seed = static_cast<std::uint64_t>(top.seed);
    cfg_.trials = top.trials;
    cfg_.baseline = top.baseline;
    cfg_.hold_intervals = static_cast<int>(top.hold_intervals);
  }

  void read_traces() {
    const Tree* t = find_entry(e_, "traces");
    if (!t) return;
    const Where wt = root_.child("traces");
    if (!t->is_sequence()) wt.fail(*t, "expected a list of trial indices");
    std::set<std::int64_t> seen;
    for (std::size_t i = 0; i < t->size(); ++i) {
      const std::int64_t k = parse_integer((*t)[i], wt.index(i), at_least(0));
      if (seen.insert(k).second) cfg_.traces.push_back(k);
    }
  }

  // Loaded by the front end before this (app/plugins.cpp); recorded here.
  void read_plugins() {
    const Tree* pl = find_entry(e_, "plugins");
    if (!pl) return;
    const Where wp = root_.child("plugins");
    if (!pl->is_sequence()) wp.fail(*pl, "expected a list of plugin library files (relative to this file's folder)");
    for (std::size_t i = 0; i < pl->size(); ++i) {
      cfg_.plugins.push_back(parse_text((*pl)[i], wp.index(i)));
      if (cfg_.plugins.back().empty()) wp.index(i).fail((*pl)[i], "a plugin file name must not be empty");
    }
  }

  // Two different chord thresholds in (0, 2]; their metric names must differ too.
  void read_recovery() {
    cfg_.metrics = MetricTable(cfg_.recovery);
    const Tree* t = find_entry(e_, "recovery");
    if (!t) return;
    const Where w = root_.child("recovery");
    if (!t->is_sequence() || t->size() != 2)
      w.fail(*t, "expected two chord thresholds [first, second], each in (0, 2] (default [0.1, 0.01])");
    for (std::size_t i = 0; i < 2; ++i)
      cfg_.recovery.chord[i] = parse_number((*t)[i], w.index(i), Range{0.0, 2.0, true, false});
    if (threshold_tag(cfg_.recovery.chord[0]) == threshold_tag(cfg_.recovery.chord[1]))
      w.fail(*t, "the two thresholds must differ");
    cfg_.metrics = MetricTable(cfg_.recovery);
  }

  // A name that must be one of the experiment's metrics (they depend on its thresholds).
  void check_metric(const std::string& name, const Where& w, const Tree& at) const {
    if (cfg_.metrics.find(name)) return;
    const std::vector<std::string> names = cfg_.metrics.names();
    const std::string near = closest_name(name, names);
    w.fail(at, fmt::format("unknown metric '{}'{}; valid: {}", name,
                           near.empty() ? "" : " (did you mean '" + near + "'?)", join_names(names)));
  }

  // The per-trial properties a comparison figure may show beside the metrics: the
  // uncensored ones, as outputs name them (<role>_<name>).
  std::vector<std::string> figure_properties() const {
    std::vector<std::string> out;
    auto add = [&out](const std::vector<PropertyInfo>& infos, const char* role) {
      for (const PropertyInfo& i : infos)
        if (i.censored_by.empty()) out.push_back(std::string(role) + "_" + i.name);
    };
    for (const SweepPoint& p : cfg_.points) {
      add(p.scenario.drift.properties, "drift");
      add(p.scenario.targets.properties, "targets");
      add(p.scenario.device_properties, "device");
      for (const StrategySpec& st : p.strategies) {
        add(st.built.properties, "strategy");
        add(st.calibration.properties, "calibration");
      }
    }
    return out;
  }

  void check_stop_metric() const {
    if (cfg_.stop.enabled) {
      const Tree& stop = *find_entry(e_, "stop");
      const Tree* m = stop.find("metric");
      check_metric(cfg_.stop.metric, root_.child("stop").child("metric"), m ? *m : stop);
    }
  }

  void check_figure_metrics() const {
    if (cfg_.render.enabled) {
      const Tree& render = *find_entry(e_, "render");
      const Tree* m = render.find("metrics");
      const std::vector<std::string> props = figure_properties();
      for (std::size_t i = 0; i < cfg_.render.metrics.size(); ++i) {
        const Tree* at = m && m->is_sequence() && i < m->size() ? &(*m)[i] : m ? m : &render;
        if (std::find(props.begin(), props.end(), cfg_.render.metrics[i]) != props.end()) continue;
        check_metric(cfg_.render.metrics[i], root_.child("render").child("metrics"), *at);
      }
    }
  }

  void read_sections() {
    if (const Tree* rd = find_entry(e_, "render")) {
      figure_schema().apply(entries_of(*rd, root_.child("render")), root_.child("render"), rd->mark(), cfg_.render,
                            "render");
      cfg_.render.enabled = true;
    }
    if (const Tree* li = find_entry(e_, "limits"))
      limits_schema().apply(entries_of(*li, root_.child("limits")), root_.child("limits"), li->mark(), cfg_.limits,
                            "limits");
    if (const Tree* st = find_entry(e_, "stop")) {
      stop_schema().apply(entries_of(*st, root_.child("stop")), root_.child("stop"), st->mark(), cfg_.stop, "stop");
      cfg_.stop.enabled = true;
    }
  }

  void read_points() {
    scen_ = find_entry(e_, "scenario");
    base_ = scen_ ? raw_scenario(*scen_, root_.child("scenario")) : RawScenario{};
    strategies_ = find_entry(e_, "strategies");
    if (const Tree* variants = find_entry(e_, "variants")) {
      read_variants(*variants);
    } else {
      if (!strategies_) root_.child("strategies").fail(doc_, "missing required key");
      const auto list = top_strategies();
      build_points("default", "", e_, doc_.mark(), base_, scen_mark(), root_.child("scenario"), list, reg_, cfg_);
    }
    for (const auto& a : strategy_axes_)
      if (std::find(cfg_.axis_names.begin(), cfg_.axis_names.end(), a) == cfg_.axis_names.end())
        cfg_.axis_names.push_back(a);
  }

  void read_variants(const Tree& variants) {
    {
      // Errors in the base scenario are reported at its own key paths, not as a variant's.
      SweepContext discover;
      build_scenario(base_, scen_mark(), root_.child("scenario").with_sweep(&discover), reg_, true);
    }
    const Where wv = root_.child("variants");
    if (!variants.is_sequence() || variants.size() == 0) wv.fail(variants, "expected a non-empty list of variants");
    std::set<std::string> names;
    for (std::size_t i = 0; i < variants.size(); ++i) read_variant(variants[i], wv.index(i), names);
  }

  void read_variant(const Tree& item, const Where& wi, std::set<std::string>& names) {
    const Entries ve = entries_of(item, wi);
    check_keys(ve, {"name", "description", "scenario", "strategies"}, wi, "a variant");
    const Tree* name = find_entry(ve, "name");
    if (!name) wi.child("name").fail(item, "missing required key");
    const std::string vname = parse_text(*name, wi.child("name"));
    if (!valid_name(vname)) wi.child("name").fail(*name, fmt::format("'{}': {}", vname, kNameRule));
    if (!names.insert(vname).second) wi.child("name").fail(*name, fmt::format("variant '{}' is named twice", vname));
    std::string vdesc;
    if (const Tree* d = find_entry(ve, "description")) vdesc = parse_text(*d, wi.child("description"));
    const Tree* vs = find_entry(ve, "scenario");
    const RawScenario patch = vs ? raw_scenario(*vs, wi.child("scenario")) : RawScenario{};
    std::vector<StrategySpec> list;
    if (const Tree* vst = find_entry(ve, "strategies")) {
      list = build_strategies(*vst, wi.child("strategies"), reg_, strategy_axes_, cfg_.axis_info);
    } else {
      if (!strategies_) wi.child("strategies").fail(item, "missing: give 'strategies' here or at the top level");
      list = top_strategies();
    }
    build_points(vname, vdesc, e_, doc_.mark(), overlay_scenario(base_, patch), item.mark(), wi.child("scenario"), list,
                 reg_, cfg_);
  }

  std::vector<StrategySpec> top_strategies() {
    return build_strategies(*strategies_, root_.child("strategies"), reg_, strategy_axes_, cfg_.axis_info);
  }
  Mark scen_mark() const { return scen_ ? scen_->mark() : doc_.mark(); }

  // The baseline must label a strategy at every point.
  void check_baseline() const {
    if (cfg_.baseline.empty()) return;
    for (const SweepPoint& p : cfg_.points) {
      std::vector<std::string> labels;
      for (const auto& s : p.strategies) labels.push_back(s.label);
      if (std::find(labels.begin(), labels.end(), cfg_.baseline) != labels.end()) continue;
      root_.child("baseline")
          .fail(*find_entry(e_, "baseline"), fmt::format("no strategy labelled '{}' in variant '{}'; labels: {}",
                                                         cfg_.baseline, p.variant, join_names(labels)));
    }
  }

  const Where root_;
  const Tree& doc_;
  const Entries e_;
  const Registry& reg_;
  ExperimentConfig cfg_;
  const Tree* scen_ = nullptr;
  const Tree* strategies_ = nullptr;
  RawScenario base_;
  std::vector<std::string> strategy_axes_;
};

}  // namespace

ExperimentConfig parse_experiment(const std::string& text, const std::string& file, const Registry& reg,
                                  const Overrides& ov) {
  const Tree doc = parse_yaml(text, file);
  if (!doc.defined() || doc.is_null()) Where{file, ""}.fail(Mark{}, "the file is empty");
  const ConfigWarnings warnings;
  ExperimentConfig cfg = ExperimentReader(file, doc, reg).read(ov);
  cfg.source = text;
  cfg.warnings = warnings.all();
  return cfg;
}

ExperimentConfig load_experiment(const std::string& path, const Registry& reg, const Overrides& ov) {
  return parse_experiment(read_input_file(path, "configuration file", kMaxConfigBytes), printable_utf8(path), reg, ov);
}

}  // namespace poltrack
