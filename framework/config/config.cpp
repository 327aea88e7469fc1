#include "framework/config/config.hpp"

#include "framework/config/framework_schemas.hpp"
#include "framework/config/reading/names.hpp"
#include "framework/config/reading/scenario.hpp"
#include "framework/config/reading/strategies.hpp"
#include "framework/config/reading/sweep_plan.hpp"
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

// The parts of one experiment file, read in the order their errors are reported.
class ExperimentReader {
 public:
  ExperimentReader(const std::string& file, const Tree& doc, const Registry& reg)
      : root_{file, ""}, doc_(doc), entries_(entries_of(doc, root_)), reg_(reg) {}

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
          .fail(*find_entry(entries_, "stop"), fmt::format("must be >= trials ({})", cfg_.trials));
    normalize(cfg_);
    return std::move(cfg_);
  }

 private:
  void read_top(const Overrides& ov) {
    TopOptions top;
    top_schema().apply(entries_, root_, doc_.mark(), top, "the experiment", top_level_keys());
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
    const Tree* t = find_entry(entries_, "traces");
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
    const Tree* pl = find_entry(entries_, "plugins");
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
    const Tree* t = find_entry(entries_, "recovery");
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
      const Tree& stop = *find_entry(entries_, "stop");
      const Tree* m = stop.find("metric");
      check_metric(cfg_.stop.metric, root_.child("stop").child("metric"), m ? *m : stop);
    }
  }

  void check_figure_metrics() const {
    if (cfg_.render.enabled) {
      const Tree& render = *find_entry(entries_, "render");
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
    if (const Tree* rd = find_entry(entries_, "render")) {
      figure_schema().apply(entries_of(*rd, root_.child("render")), root_.child("render"), rd->mark(), cfg_.render,
                            "render");
      cfg_.render.enabled = true;
    }
    if (const Tree* li = find_entry(entries_, "limits"))
      limits_schema().apply(entries_of(*li, root_.child("limits")), root_.child("limits"), li->mark(), cfg_.limits,
                            "limits");
    if (const Tree* st = find_entry(entries_, "stop")) {
      stop_schema().apply(entries_of(*st, root_.child("stop")), root_.child("stop"), st->mark(), cfg_.stop, "stop");
      cfg_.stop.enabled = true;
    }
  }

  void read_points() {
    scen_ = find_entry(entries_, "scenario");
    base_ = scen_ ? raw_scenario(*scen_, root_.child("scenario")) : RawScenario{};
    strategies_ = find_entry(entries_, "strategies");
    if (const Tree* variants = find_entry(entries_, "variants")) {
      read_variants(*variants);
    } else {
      if (!strategies_) root_.child("strategies").fail(doc_, "missing required key");
      const auto list = top_strategies();
      build_points({"default", "", &entries_, doc_.mark(), base_, scen_mark(), root_.child("scenario"), list}, reg_,
                   cfg_);
    }
    for (const auto& a : strategy_axes_)
      if (std::find(cfg_.axis_names.begin(), cfg_.axis_names.end(), a) == cfg_.axis_names.end())
        cfg_.axis_names.push_back(a);
  }

  void read_variants(const Tree& variants) {
    {
      // Errors in the base scenario are reported at its own key paths, not as a variant's.
      const SweepDiscovery sweeps_allowed;
      build_scenario(base_, scen_mark(), root_.child("scenario"), reg_, true);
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
    build_points(
        {vname, vdesc, &entries_, doc_.mark(), overlay_scenario(base_, patch), item.mark(), wi.child("scenario"), list},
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
          .fail(*find_entry(entries_, "baseline"), fmt::format("no strategy labelled '{}' in variant '{}'; labels: {}",
                                                               cfg_.baseline, p.variant, join_names(labels)));
    }
  }

  const Where root_;
  const Tree& doc_;
  const Entries entries_;
  const Registry& reg_;
  ExperimentConfig cfg_;
  const Tree* scen_ = nullptr;
  const Tree* strategies_ = nullptr;
  RawScenario base_;
  std::vector<std::string> strategy_axes_;
};

}  // namespace

ConfigDocument parse_config_document(std::string text, const std::string& file) {
  Tree tree = parse_yaml(text, file);
  return {file, file, std::move(text), std::move(tree)};
}

ConfigDocument read_config_document(const std::string& path) {
  ConfigDocument doc =
      parse_config_document(read_input_file(path, "configuration file", kMaxConfigBytes), printable_utf8(path));
  doc.path = path;
  return doc;
}

ExperimentConfig parse_experiment(const ConfigDocument& doc, const Registry& reg, const Overrides& ov) {
  if (!doc.tree.defined() || doc.tree.is_null()) Where{doc.file, ""}.fail(Mark{}, "the file is empty");
  const ConfigWarnings warnings;
  ExperimentConfig cfg = ExperimentReader(doc.file, doc.tree, reg).read(ov);
  cfg.source = doc.text;
  cfg.warnings = warnings.all();
  return cfg;
}

ExperimentConfig parse_experiment(const std::string& text, const std::string& file, const Registry& reg,
                                  const Overrides& ov) {
  return parse_experiment(parse_config_document(text, file), reg, ov);
}

ExperimentConfig load_experiment(const std::string& path, const Registry& reg, const Overrides& ov) {
  return parse_experiment(read_config_document(path), reg, ov);
}

}  // namespace poltrack
