#include "framework/config/reading/strategies.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "framework/config/config.hpp"
#include "framework/config/framework_schemas.hpp"
#include "framework/config/reading/names.hpp"
#include "framework/config/reading/scenario.hpp"
#include "framework/config/sweep.hpp"
#include "framework/config/tree_json.hpp"
#include "framework/config/units.hpp"
#include "framework/format/file_names.hpp"
#include "framework/format/names.hpp"
#include "framework/loop/stage_properties.hpp"

namespace poltrack {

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

namespace {

// One strategy entry: its sweeps are discovered when a SweepDiscovery is alive.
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
      const Where wd = wi.child("driven_stages");
      const SweepDiscovery::Pause not_swept;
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
    const SweepDiscovery::Pause not_swept;
    spec.label = parse_text(*label_node, wi.child("label"));
    if (!valid_name(spec.label)) wi.child("label").fail(*label_node, fmt::format("'{}': {}", spec.label, kNameRule));
  } else {
    spec.label = spec.name + (spec.built.oracle && spec.name != "oracle" ? "[oracle]" : "");
  }
  spec.base = spec.label;  // the sweep values of its own parameters follow
  return spec;
}

// The strategies read so far, their labels and file names kept distinct.
class StrategyList {
 public:
  StrategyList(const Registry& reg, std::vector<std::string>& axis_names,
               std::map<std::string, ExperimentConfig::AxisInfo>& axis_info)
      : reg_(reg), axis_names_(axis_names), axis_info_(axis_info) {}

  // One entry, multiplied out over its own sweeps.
  void add_entry(const Tree& item, const Where& wi) {
    std::optional<Tree> label_node;
    std::vector<SweepAxis> axes;
    const StrategySpec first = [&] {
      const SweepDiscovery sweep;
      StrategySpec spec = build_strategy(item, wi, reg_, label_node);
      axes = sweep.axes();
      return spec;
    }();
    const std::string base = label_node ? first.label : first.name;
    std::vector<std::string> params, names;
    for (const SweepAxis& a : axes) {
      params.push_back(a.path.substr(wi.path.size() + 1));
      names.push_back(strategy_axis(base, params.back()));
      axis_info_[names.back()] = {a.unit, a.scale};
    }
    const std::size_t combos = combinations(axes);
    if (combos > kMaxStrategies || out_.size() + combos > kMaxStrategies)
      wi.fail(axes.front().mark,
              fmt::format("the strategy sweeps make {} strategies: at most {} are supported",
                          combos == SIZE_MAX ? std::string("more than 2^64") : std::to_string(out_.size() + combos),
                          kMaxStrategies));
    for (std::size_t k = 0; k < combos; ++k) {
      StrategySpec spec = first;
      if (!axes.empty()) {
        const std::vector<std::size_t> c = combination(axes, k);
        spec = build_strategy(assigned(item, assignments(axes, c)), wi, reg_, label_node);
        std::vector<std::pair<std::string, std::string>> values;
        for (std::size_t a = 0; a < c.size(); ++a) {
          values.emplace_back(params[a], axes[a].texts[c[a]]);
          spec.axes.push_back({names[a], values.back().second, params[a]});
        }
        spec.label = swept_label(spec.base, values);
      }
      check_label(spec.label, item, label_node ? *label_node : item, wi);
      out_.push_back(std::move(spec));
    }
    for (const auto& nm : names)
      if (std::find(axis_names_.begin(), axis_names_.end(), nm) == axis_names_.end()) axis_names_.push_back(nm);
  }

  std::vector<StrategySpec> take() { return std::move(out_); }

 private:
  // A label valid, and distinct from every other in itself and as a file name.
  void check_label(const std::string& label, const Tree& item, const Tree& at, const Where& wi) {
    if (!valid_name(label))
      wi.fail(item,
              fmt::format("the strategy label '{}' made from the sweep values is not valid: {}", label, kNameRule));
    if (!labels_.insert(label).second)
      wi.child("label").fail(at, fmt::format("label '{}' is used twice; give each strategy a distinct 'label'", label));
    if (const auto [f, fresh] = file_names_.emplace(file_safe(label), label); !fresh)
      wi.child("label").fail(at, fmt::format("labels '{}' and '{}' have the same file name '{}' "
                                             "(format/file_names.hpp); give one another 'label'",
                                             f->second, label, f->first));
  }

  const Registry& reg_;
  std::vector<std::string>& axis_names_;
  std::map<std::string, ExperimentConfig::AxisInfo>& axis_info_;
  std::vector<StrategySpec> out_;
  std::set<std::string> labels_;
  std::map<std::string, std::string> file_names_;  // file_safe(label) -> label
};

}  // namespace

// The strategy list, each entry multiplied out over its own parameter sweeps.
std::vector<StrategySpec> build_strategies(const Tree& n, const Where& w, const Registry& reg,
                                           std::vector<std::string>& axis_names,
                                           std::map<std::string, ExperimentConfig::AxisInfo>& axis_info) {
  if (!n.is_sequence() || n.size() == 0)
    w.fail(n, fmt::format("expected a non-empty list of strategies; valid: {}", join_names(reg.strategies.names())));
  StrategyList list(reg, axis_names, axis_info);
  for (std::size_t i = 0; i < n.size(); ++i) list.add_entry(n[i], w.index(i));
  return list.take();
}

}  // namespace poltrack
