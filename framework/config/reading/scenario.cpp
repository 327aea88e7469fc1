#include "framework/config/reading/scenario.hpp"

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
#include "framework/config/sweep.hpp"
#include "framework/config/tree_json.hpp"
#include "framework/config/units.hpp"
#include "framework/format/file_names.hpp"
#include "framework/loop/stage_properties.hpp"

namespace poltrack {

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

Section overlay_plugin(const Section& base, const Section& patch, std::string_view key) {
  if (patch.present && base.present) {
    const Tree* a = find_entry(base.entries, key);
    const Tree* b = find_entry(patch.entries, key);
    if (a && b && a->is_scalar() && b->is_scalar() && a->text() != b->text()) return patch;
  }
  return overlay_section(base, patch);
}

namespace {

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

// The device's stages, in the light's path.
std::vector<StageParams> parse_stages(const Tree& list, const Where& w) {
  if (!list.is_sequence() || list.size() == 0 || list.size() > static_cast<std::size_t>(kMaxStages))
    w.fail(list, fmt::format("expected a list of 1 to {} stages", kMaxStages));
  std::vector<StageParams> stages;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const Tree n = list[i];
    StageParams p;
    stage_schema().apply(entries_of(n, w.index(i)), w.index(i), n.mark(), p, "a stage");
    stages.push_back(p);
  }
  return stages;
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
  if (const Tree* st = find_entry(s.entries, "stages")) d.stages = parse_stages(*st, w.child("stages"));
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

}  // namespace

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

namespace {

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

}  // namespace

ScenarioSpec build_scenario(const RawScenario& r, const Mark& where_mark, const Where& w, const Registry& reg,
                            bool partial) {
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

}  // namespace poltrack
