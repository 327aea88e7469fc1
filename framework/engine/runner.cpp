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

TrialResult run_trial(const ExperimentConfig& cfg, const TrialKey& key, bool trace) {
  const SweepPoint& point = cfg.points[static_cast<std::size_t>(key.point)];
  const StrategySpec& spec = point.strategies[static_cast<std::size_t>(key.strategy)];

  TrialResult result;
  result.key = key;
  PreparedTrial trial = make_trial(cfg, key, TrialOptions{trace, std::nullopt});
  result.estimated = std::move(trial.estimated);
  SimEnvironment& env = *trial.environment;
  Strategy& strategy = *trial.strategy;

  const auto t0 = std::chrono::steady_clock::now();
  try {
    strategy.run(env);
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
