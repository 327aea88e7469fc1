#include "framework/config/config.hpp"
#include "framework/config/framework_schemas.hpp"
#include "framework/config/tree_json.hpp"
#include "framework/core/fnv1a.hpp"

#include <fmt/format.h>

namespace poltrack {
namespace {

nlohmann::json sop_json(const Stokes& s) { return {s.x(), s.y(), s.z()}; }

nlohmann::json axes_json(const std::vector<AxisValue>& axes) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& a : axes) j[a.axis] = a.value;
  return j;
}

nlohmann::json point_json(const SweepPoint& p) {
  nlohmann::json jv;
  jv["variant"] = p.variant;
  jv["axes"] = axes_json(p.axes);
  jv["periods"] = p.clock.periods;
  jv["period_s"] = p.clock.period_s;
  const ScenarioSpec& s = p.scenario;
  auto& js = jv["scenario"];
  js["start_sop"] = sop_json(s.start_sop);
  js["drift"] = to_json(s.drift.params);
  js["drift"]["plant"] = s.drift_name;
  js["targets"] = to_json(s.targets.params);
  js["targets"]["plant"] = s.targets_name;
  js["device"] = to_json(s.device_model.params);
  js["device"]["model"] = s.device_model_name;
  js["device"]["v_limit"] = s.device.v_limit;
  js["device"]["datasheet_sd"] = s.device.datasheet_sd;
  js["device"]["initial"] = s.device.initial;
  for (const auto& st : s.device.stages) js["device"]["stages"].push_back(to_json(stage_schema().to_tree(st)));
  if (s.device.spread.any()) js["device"]["spread"] = to_json(spread_schema().to_tree(s.device.spread));
  js["polarimeter"] = to_json(polarimeter_schema().to_tree(s.polarimeter));
  js["calibration"] = to_json(calibration_schema().to_tree(s.calibration));
  for (const auto& st : p.strategies) {
    nlohmann::json q = to_json(st.built.params);
    q["strategy"] = st.name;
    q["label"] = st.label;
    q["calibration"] = to_json(st.calibration.params);
    q["calibration"]["method"] = st.calibration_name;
    q["driven_stages"] = st.driven_stages;
    q["oracle"] = st.built.oracle;
    q["axes"] = axes_json(st.axes);
    jv["strategies"].push_back(q);
  }
  return jv;
}

}  // namespace

void normalize(ExperimentConfig& cfg) {
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : cfg.points) points.push_back(point_json(p));
  // The identity: everything that fixes a trial's numbers, and nothing else, so a
  // store can be resumed or extended with more trials, another stopping rule or
  // other traces, and is refused for anything else.
  nlohmann::json id;
  id["experiment"] = cfg.experiment;
  id["seed"] = cfg.seed;
  id["points"] = points;
  if (cfg.recovery != RecoveryThresholds{}) id["recovery"] = cfg.recovery.chord;
  id["hold_intervals"] = cfg.hold_intervals;
  cfg.identity = fmt::format("{:016x}", fnv1a(id.dump()));

  nlohmann::json j;
  j["experiment"] = cfg.experiment;
  j["description"] = cfg.description;
  j["seed"] = cfg.seed;
  j["trials"] = cfg.trials;
  j["traces"] = cfg.traces;
  j["baseline"] = cfg.baseline;
  j["hold_intervals"] = cfg.hold_intervals;
  j["axes"] = cfg.axis_names;
  if (cfg.stop.enabled) j["stop"] = to_json(stop_schema().to_tree(cfg.stop));
  if (cfg.render.enabled) j["render"] = to_json(figure_schema().to_tree(cfg.render));
  if (!cfg.plugins.empty()) j["plugins"] = cfg.plugins;
  if (cfg.recovery != RecoveryThresholds{}) j["recovery"] = cfg.recovery.chord;
  if (cfg.limits.memory > 0 || cfg.limits.disk > 0) j["limits"] = to_json(limits_schema().to_tree(cfg.limits));
  j["points"] = points;
  cfg.normalized = j;
  cfg.hash = fmt::format("{:016x}", fnv1a(j.dump()));
}

}  // namespace poltrack
