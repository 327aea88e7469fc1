#include "framework/engine/runner.hpp"

#include <algorithm>
#include <chrono>

#include "framework/loop/environment.hpp"

namespace poltrack {

std::vector<TrialKey> trials_of(const ExperimentConfig& cfg, std::int32_t point, std::int64_t first,
                                std::int64_t last) {
  std::vector<TrialKey> keys;
  const std::size_t n = cfg.points[static_cast<std::size_t>(point)].strategies.size();
  for (std::int64_t t = first; t < last; ++t)
    for (std::size_t s = 0; s < n; ++s) keys.push_back({point, static_cast<std::int32_t>(s), t});
  return keys;
}

bool traced(const ExperimentConfig& cfg, const TrialKey& key) {
  return std::find(cfg.traces.begin(), cfg.traces.end(), key.trial) != cfg.traces.end();
}

namespace {
RandomStream stream(const ExperimentConfig& cfg, const TrialKey& key, Purpose p) {
  return RandomStream(StreamKey{cfg.seed, static_cast<std::uint32_t>(key.point),
                                static_cast<std::uint32_t>(key.trial), p});
}
}  // namespace

std::vector<StageParams> calibrated_stages(const ExperimentConfig& cfg, const TrialKey& key) {
  const ScenarioSpec& sc = cfg.points[static_cast<std::size_t>(key.point)].scenario;
  RandomStream rng = stream(cfg, key, Purpose::calibration);
  const double mean = sc.calibration.error_mean, sd = sc.calibration.error_sd;
  std::vector<StageParams> est = sc.device.stages;
  for (StageParams& p : est)
    for (double* x : {&p.v_pi, &p.v0, &p.va_bias, &p.vc_bias}) *x += mean + sd * rng.normal();
  return est;
}

TrialResult run_trial(const ExperimentConfig& cfg, const TrialKey& key, bool trace) {
  const SweepPoint& point = cfg.points[static_cast<std::size_t>(key.point)];
  const ScenarioSpec& sc = point.scenario;
  const StrategySpec& spec = point.strategies[static_cast<std::size_t>(key.strategy)];
  const int stages = static_cast<int>(sc.device.stages.size());

  TrialResult result;
  result.key = key;
  result.estimated = calibrated_stages(cfg, key);

  StrategyContext plant_ctx{stages, RandomStream{}};
  EnvironmentSetup setup;
  setup.clock = point.clock;
  setup.true_device = Device(sc.device.stages, sc.device.v_limit);
  setup.calibrated_device = Device(result.estimated, sc.device.v_limit);
  setup.polarimeter = Polarimeter(sc.polarimeter);
  setup.s_in0 = sc.start_sop;
  setup.initial_voltages = Voltages::zeros(stages);
  for (std::size_t i = 0; i < sc.device.initial.size(); ++i)
    setup.initial_voltages[static_cast<int>(i)] = sc.device.initial[i];
  setup.drift = sc.drift.make(plant_ctx);
  setup.targets = sc.targets.make(plant_ctx);
  setup.drift_rng = stream(cfg, key, Purpose::drift);
  setup.target_rng = stream(cfg, key, Purpose::targets);
  setup.polarimeter_rng = stream(cfg, key, Purpose::polarimeter);
  setup.trace = trace;

  SimEnvironment env(std::move(setup));
  std::unique_ptr<Strategy> strategy =
      spec.built.make(StrategyContext{stages, stream(cfg, key, Purpose::strategy)});

  const auto t0 = std::chrono::steady_clock::now();
  try {
    strategy->run(env);
  } catch (const PlantError& e) {
    throw PlantError(fmt::format("point {} ({}), strategy '{}', trial {}: {}", key.point, point.variant, spec.label,
                                 key.trial, e.what()));
  } catch (const StrategyError& e) {
    throw StrategyError(fmt::format("point {} ({}), strategy '{}', trial {}: {}", key.point, point.variant,
                                    spec.label, key.trial, e.what()));
  }
  const auto t1 = std::chrono::steady_clock::now();
  if (!env.done())
    throw StrategyError(fmt::format("point {} ({}), strategy '{}', trial {}: the strategy returned "
                                    "after {} of {} periods",
                                    key.point, point.variant, spec.label, key.trial, env.period(),
                                    point.clock.periods));
  result.seconds = std::chrono::duration<double>(t1 - t0).count();
  result.metrics = env.recorder().finish();
  result.oracle_used = env.oracle_used();
  result.chord_hist = env.recorder().chord_histogram();
  result.track_hist = env.recorder().track_histogram();
  result.recover_0p1 = env.recorder().recovery_0p1();
  result.recover_0p01 = env.recorder().recovery_0p01();
  result.trace = env.recorder().trace();
  return result;
}

}  // namespace poltrack
