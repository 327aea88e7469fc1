// No strategy but an oracle reads any truth. Every registered strategy, at its defaults,
// on a moving, noisy scenario with target changes: one that is not an oracle never calls
// the port's oracle, is built without the true start SOP (unknown_sop()), and does
// exactly the same when it is handed the truth instead — so it never reads it.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/engine/runner.hpp"
#include "framework/engine/trial_factory.hpp"

using namespace poltrack;

namespace {

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

TrialMetrics run(PreparedTrial& t) {
  t.strategy->run(*t.environment);
  return t.environment->recorder().finish();
}

}  // namespace

TEST(Honesty, NoStrategyButAnOracleReadsTheTruth) {
  std::string yaml =
      "experiment: honest\nseed: 5\ntrials: 1\nperiods: 300\nscenario:\n  start_sop: [0.6, 0, 0.8]\n"
      "  drift: {plant: scrambler, rate: 3.0e4}\n  targets: {plant: switching, every: 40}\n"
      "  polarimeter: {noise_deg: 0.25}\nstrategies:\n";
  for (const std::string& name : registry().strategies.names()) yaml += "  - {strategy: " + name + "}\n";
  const ExperimentConfig cfg = parse_experiment(yaml, "honest.yaml", registry());
  const SweepPoint& point = cfg.points[0];
  int honest = 0;
  for (std::size_t s = 0; s < point.strategies.size(); ++s) {
    const StrategySpec& spec = point.strategies[s];
    const TrialKey key{0, static_cast<std::int32_t>(s), 0};
    PreparedTrial told = make_trial(cfg, key);
    PreparedTrial untold = make_trial(cfg, key);
    TrialContext ctx;
    ctx.stages = 1;
    ctx.clock = point.clock;
    ctx.rng = trial_stream(cfg, key, Purpose::strategy);
    ctx.start_sop = point.scenario.start_sop;  // the truth
    told.strategy = spec.built.make(ctx);
    const TrialMetrics with_truth = run(told), without = run(untold);
    const SimEnvironment &told_env = *told.environment, &untold_env = *untold.environment;
    if (spec.built.oracle) {
      EXPECT_TRUE(told_env.oracle_used() || untold_env.oracle_used()) << spec.label << " is an oracle";
      continue;
    }
    ++honest;
    EXPECT_FALSE(untold_env.oracle_used()) << spec.label << " asked the port for the truth";
    for (std::size_t m = 0; m < kMetricCount; ++m) {
      const double a = with_truth.values[m], b = without.values[m];
      EXPECT_TRUE(a == b || (std::isnan(a) && std::isnan(b)))
          << spec.label
          << " does differently when told the true start SOP: " << metric_info(static_cast<Metric>(m)).name;
    }
  }
  EXPECT_GE(honest, 6) << "hybrid, hold, nlopt, predictive, sgd, spsa";
}
