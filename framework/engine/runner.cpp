#include "framework/engine/runner.hpp"
#include "framework/loop/stage_properties.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>

#include "framework/core/stop_signal.hpp"
#include "framework/loop/environment.hpp"

namespace poltrack {

Shard parse_shard(const std::string& text) {
  auto number = [&](std::string_view part, std::int64_t& out) {
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), out);
    return ec == std::errc{} && end == part.data() + part.size() && !part.empty();
  };
  const auto slash = text.find('/');
  Shard s;
  if (slash == std::string::npos || !number(std::string_view(text).substr(0, slash), s.index) ||
      !number(std::string_view(text).substr(slash + 1), s.count) || s.count < 1 || s.count > kMaxShards ||
      s.index < 1 || s.index > s.count)
    throw Error(ErrorCategory::bad_input,
                fmt::format("--shard '{}': give I/N, shard I of N with 1 <= I <= N <= {}", text, kMaxShards));
  return s;
}

bool traced(const ExperimentConfig& cfg, const TrialKey& key) {
  return std::find(cfg.traces.begin(), cfg.traces.end(), key.trial) != cfg.traces.end();
}

namespace {

void add_columns(std::vector<PropertyColumn>& out, const std::vector<PropertyInfo>& infos, const char* role) {
  for (const PropertyInfo& i : infos) {
    const std::string column = std::string(role) + "_" + i.name;
    bool seen = false;
    for (const auto& c : out) seen = seen || c.column == column;
    if (!seen) out.push_back({column, i});
  }
}

// The values a plugin reported, as columns; every declared property once (NaN if unset).
template <class Who>
void collect(const std::vector<PropertyInfo>& declared, const TrialProperties& reported, const char* role,
             const Who& who, std::vector<std::pair<std::string, double>>& out) {
  for (const auto& [name, value] : reported.values()) {
    bool known = false;
    for (const PropertyInfo& d : declared) known = known || d.name == name;
    if (!known)
      throw Error(ErrorCategory::internal,
                  fmt::format("{} reported the property '{}', which it does not declare", who(), name));
  }
  for (const PropertyInfo& d : declared) {
    double v = std::numeric_limits<double>::quiet_NaN();
    for (const auto& [name, value] : reported.values())
      if (name == d.name) v = value;
    out.emplace_back(std::string(role) + "_" + d.name, v);
  }
}

std::string trial_name(const ExperimentConfig& cfg, const TrialKey& key) {
  const SweepPoint& point = cfg.point(key.point);
  return fmt::format("point {} ({}), strategy '{}', trial {}", key.point, point.variant,
                     point.strategy(key.strategy).label, key.trial);
}

}  // namespace

void check_estimates(const ExperimentConfig& cfg, const TrialKey& key, const std::vector<StageParams>& estimated) {
  const SweepPoint& point = cfg.point(key.point);
  const StrategySpec& spec = point.strategy(key.strategy);
  const CalibrationOptions& c = point.scenario.calibration;
  for (std::size_t k = 0; k < estimated.size(); ++k) {
    visit_fields(estimated[k], [&](const auto& f, double v) {
      if (!std::isfinite(v))
        throw Error(ErrorCategory::bad_input,
                    fmt::format("{}: {}: the calibration '{}' estimated {} of stage {} as {} V, which no model can "
                                "take; check scenario.calibration (error_mean {} V, error_sd {} V), the device's "
                                "stages and the calibration's options",
                                cfg.file, trial_name(cfg, key), spec.calibration_name, f.name, k + 1, v, c.error_mean,
                                c.error_sd));
    });
  }
}

void check_metrics(const ExperimentConfig& cfg, const TrialKey& key, const TrialMetrics& metrics) {
  for (std::size_t m = 0; m < kMetricCount; ++m)
    if (std::isinf(metrics.values[m]))  // NaN is a metric the trial leaves undefined
      throw Error(ErrorCategory::internal,
                  fmt::format("{}: {}: the metric {} is {}, which no metric may be; the trial is not stored", cfg.file,
                              trial_name(cfg, key), cfg.metrics[static_cast<Metric>(m)].name, metrics.values[m]));
}

std::vector<PropertyColumn> property_columns(const ExperimentConfig& cfg, std::int32_t point, std::int32_t strategy) {
  const SweepPoint& p = cfg.point(point);
  std::vector<PropertyColumn> out;
  add_columns(out, p.scenario.drift.properties, "drift");
  add_columns(out, p.scenario.targets.properties, "targets");
  add_columns(out, p.scenario.device_properties, "device");
  add_columns(out, p.strategy(strategy).built.properties, "strategy");
  add_columns(out, p.strategy(strategy).calibration.properties, "calibration");
  return out;
}

std::vector<PropertyColumn> property_columns(const ExperimentConfig& cfg) {
  std::vector<PropertyColumn> out;
  for (const SweepPoint& p : cfg.points) {
    add_columns(out, p.scenario.drift.properties, "drift");
    add_columns(out, p.scenario.targets.properties, "targets");
    add_columns(out, p.scenario.device_properties, "device");
  }
  for (const SweepPoint& p : cfg.points)
    for (const StrategySpec& s : p.strategies) add_columns(out, s.built.properties, "strategy");
  for (const SweepPoint& p : cfg.points)
    for (const StrategySpec& s : p.strategies) add_columns(out, s.calibration.properties, "calibration");
  return out;
}

TrialResult run_trial(const ExperimentConfig& cfg, const TrialKey& key, bool trace) {
  const SweepPoint& point = cfg.point(key.point);
  const StrategySpec& spec = point.strategy(key.strategy);

  TrialResult result;
  result.key = key;
  PreparedTrial trial = make_trial(cfg, key, TrialOptions{trace, std::nullopt});
  check_estimates(cfg, key, trial.estimated);  // before a strategy is handed them
  result.estimated = std::move(trial.estimated);
  SimEnvironment& env = *trial.environment;
  Strategy& strategy = *trial.strategy;

  const auto t0 = std::chrono::steady_clock::now();
  try {
    strategy.run(env);
  } catch (const PlantError& e) {
    throw PlantError(fmt::format("{}: {}", trial_name(cfg, key), e.what()));
  } catch (const StrategyError& e) {
    throw StrategyError(fmt::format("{}: {}", trial_name(cfg, key), e.what()));
  }
  const auto t1 = std::chrono::steady_clock::now();
  if (env.interrupted()) throw_if_stopped(fmt::format("{} was cut short and is not kept", trial_name(cfg, key)));
  if (!env.done())
    throw StrategyError(fmt::format("{}: the strategy returned after {} of {} periods", trial_name(cfg, key),
                                    env.period(), point.clock.periods));
  result.seconds = std::chrono::duration<double>(t1 - t0).count();
  result.metrics = env.recorder().finish();
  result.estimated.clear();  // the calibration's last estimate (refits may have moved it)
  for (int k = 0; k < env.calibrated_device().stages(); ++k)
    result.estimated.push_back(env.calibrated_device().stage(k));
  check_estimates(cfg, key, result.estimated);
  check_metrics(cfg, key, result.metrics);
  result.oracle_used = env.oracle_used();
  result.histograms.chord = env.recorder().chord_histogram();
  result.histograms.track = env.recorder().track_histogram();
  const Recorder& rec = env.recorder();
  result.histograms.after_change = {rec.recovery(0), rec.recovery(1)};
  result.histograms.after_transient = {rec.transient_recovery(0), rec.transient_recovery(1)};
  result.trace = env.recorder().trace();
  // Named for a message only when one is needed (no string work per trial otherwise).
  auto who = [&](const char* role, const std::string& name) {
    return [&, role] { return fmt::format("{}: the {} '{}'", trial_name(cfg, key), role, name); };
  };
  TrialProperties drift, targets, device, own, calibration;
  env.drift().report(drift);
  if (!point.scenario.device_properties.empty()) report_drawn_stages(env.device().drawn(), device);
  env.targets().report(targets);
  strategy.report(own);
  collect(point.scenario.drift.properties, drift, "drift", who("drift plant", point.scenario.drift_name),
          result.properties);
  collect(point.scenario.targets.properties, targets, "targets", who("target schedule", point.scenario.targets_name),
          result.properties);
  collect(point.scenario.device_properties, device, "device", who("device", "model"), result.properties);
  collect(spec.built.properties, own, "strategy", who("strategy", spec.name), result.properties);
  env.report_calibration(calibration, spec.calibration_name != "none");
  collect(spec.calibration.properties, calibration, "calibration", who("calibration", spec.calibration_name),
          result.properties);
  return result;
}

}  // namespace poltrack
