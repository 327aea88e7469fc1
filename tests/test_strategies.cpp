// Every registered strategy under the same contract: acquisition and noise floor
// on a static input, robustness to broken readings, the oracle as a lower bound.
#include <gtest/gtest.h>

#include <random>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/config/yaml_tree.hpp"
#include "framework/engine/runner.hpp"
#include "tests/alloc_counter.hpp"
#include "tests/fake_ports.hpp"
#include "tests/random_cases.hpp"

using namespace poltrack;
using test::random_sop;

namespace {
const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

std::unique_ptr<Strategy> make_strategy(const std::string& name, const std::string& params, int stages = 1) {
  const Built<Strategy> b = registry().strategies.build(name, parse_yaml(params, "test"), Where{"test", "strategy"});
  return b.make(TrialContext{stages, TrialClock{}, RandomStream(StreamKey{9, 0, 0, Purpose::strategy})});
}

std::string fmt_sop(const Stokes& s) { return fmt::format("[{:.17g}, {:.17g}, {:.17g}]", s.x(), s.y(), s.z()); }

// A static input, a fixed target, exact calibration, a noise-free polarimeter.
ExperimentConfig static_case(const std::string& strategy, const Stokes& s_in, const Stokes& t, std::uint64_t seed,
                             int periods) {
  const std::string text = fmt::format(
      "experiment: floor\nseed: {}\ntrials: 1\nperiods: {}\ntraces: [0]\n"
      "scenario:\n  start_sop: {}\n  drift: {{plant: static}}\n  targets: {{plant: fixed, state: {}}}\n"
      "  calibration: {{error_mean: 0, error_sd: 0}}\nstrategies:\n  - {}\n",
      seed, periods, fmt_sop(s_in), fmt_sop(t), strategy);
  return parse_experiment(text, "floor.yaml", registry());
}

struct FloorCase {
  const char* strategy;
  int within;    // periods allowed to the first chord < 0.01
  int required;  // of 20 random cases, how many must make it and stay
};

}  // namespace

// From 20 random cases (random input SOP and target; random electrode voltages for
// the search strategies, the scenario's zero voltages otherwise) the strategy gets
// below chord 0.01 within the stated periods and stays at the floor: the median
// chord of the periods whose voltages it set itself (probes excluded, their error is
// the price of probing) over the second half of the trial is below 0.01. Pure
// gradient methods can start near the error maximum (chord 2), where the gradient
// vanishes; the required counts state how often they get out in time here (with
// 5000-period trials and these 20 cases: sgd 18, sgd with momentum 19, spsa 16;
// over 60 other cases sgd reached 0.01 in 59, spsa in 57, within 3600 periods; on
// the 20 cases clang drew before random_sop sequenced its draws, sgd made it in 16).
TEST(Strategies, ReachTheirNoiseFloorOnAStaticInput) {
  const FloorCase cases[] = {
      {"{strategy: hybrid}", 50, 20},
      {"{strategy: hybrid, stabilizer: spsa}", 50, 20},
      {"{strategy: hybrid, gradient: oracle}", 50, 20},
      {"{strategy: hybrid, stabilizer: none}", 2, 19},  // holds whatever the first reading within eps gave
      {"{strategy: oracle}", 2, 20},
      {"{strategy: sgd, start: random}", 4000, 18},
      {"{strategy: sgd, start: random, momentum: 0.5}", 4000, 19},
      {"{strategy: spsa, start: random}", 4000, 16},
  };
  for (const FloorCase& c : cases) {
    std::mt19937_64 gen(17);
    int made_it = 0;
    for (int k = 0; k < 20; ++k) {
      const Stokes s = random_sop(gen), t = random_sop(gen);
      const ExperimentConfig cfg = static_case(c.strategy, s, t, 100 + static_cast<std::uint64_t>(k), 5000);
      const TrialResult r = run_trial(cfg, TrialKey{0, 0, 0}, true);
      ASSERT_EQ(r.trace.size(), 5000u);
      int first = -1;
      for (const TraceRow& row : r.trace)
        if (row.chord < 0.01) {
          first = static_cast<int>(row.period);
          break;
        }
      std::vector<double> own;
      for (std::size_t i = r.trace.size() / 2; i < r.trace.size(); ++i)
        if (r.trace[i].phase != Phase::probe) own.push_back(r.trace[i].chord);
      ASSERT_FALSE(own.empty()) << c.strategy;
      std::nth_element(own.begin(), own.begin() + static_cast<long>(own.size() / 2), own.end());
      made_it += first >= 1 && first <= c.within && own[own.size() / 2] < 0.01;
    }
    EXPECT_GE(made_it, c.required) << c.strategy;
  }
}

TEST(Strategies, ForwardDifferencesStallAtTheirFloor) {
  // On the cone-shaped chord cost a forward difference is biased by about dd * pi/|v_pi|,
  // so forward-difference SGD acquires but stalls near that floor (documented in docs/strategies-and-plants.md).
  std::mt19937_64 gen(18);
  int acquired = 0;
  for (int k = 0; k < 10; ++k) {
    const ExperimentConfig cfg = static_case("{strategy: sgd, start: random, differences: forward}", random_sop(gen),
                                             random_sop(gen), 200 + static_cast<std::uint64_t>(k), 3000);
    const TrialResult r = run_trial(cfg, TrialKey{0, 0, 0}, true);
    bool below = false;
    for (const TraceRow& row : r.trace) below = below || row.chord < 0.15;
    acquired += below;
  }
  EXPECT_GE(acquired, 9);
}

TEST(Strategies, EveryStrategySurvivesBrokenReadings) {
  for (const auto& [name, plugin] : registry().strategies.all()) {
    for (const char* params : {"{}", "{start: random}", "{gradient: oracle}", "{stabilizer: spsa}", "{eps: 0}"}) {
      // Only parameter sets the strategy has.
      const Tree n = parse_yaml(params, "test");
      bool applies = true;
      for (std::size_t i = 0; i < n.size(); ++i) {
        bool has = false;
        for (const ParamInfo& p : plugin.params) has = has || p.name == n.key(i).text();
        applies = applies && has;
      }
      if (!applies) continue;
      for (int stages : {1, 2}) {
        test::BrokenPort port(700, stages);
        make_strategy(name, params, stages)->run(port);
        EXPECT_TRUE(port.all_finite_voltages) << name << " " << params;
        EXPECT_EQ(port.measured, 700) << name << " " << params;
        EXPECT_TRUE(port.done());
      }
    }
  }
}

TEST(Strategies, OracleIsALowerBoundOnTheSameTrials) {
  std::string strategies;
  for (const char* s :
       {"{strategy: oracle}", "{strategy: hybrid}", "{strategy: hybrid, label: h-oracle, gradient: oracle}",
        "{strategy: hybrid, label: h-none, stabilizer: none}", "{strategy: sgd}", "{strategy: spsa}",
        "{strategy: nlopt, label: cobyla}", "{strategy: nlopt, label: bobyqa, algorithm: LN_BOBYQA}",
        "{strategy: hold}"})
    strategies += fmt::format("  - {}\n", s);
  for (const char* noise : {"0", "0.25"}) {
    const std::string text = fmt::format(
        "experiment: bound\nseed: 4\ntrials: 12\nperiods: 1000\n"
        "scenario:\n  drift: {{plant: paper_arcs}}\n  targets: {{plant: switching}}\n  polarimeter: {{noise_deg: {}}}\n"
        "strategies:\n{}",
        noise, strategies);
    const ExperimentConfig cfg = parse_experiment(text, "bound.yaml", registry());
    const auto& st = cfg.points[0].strategies;
    ASSERT_EQ(st[0].label, "oracle");
    EXPECT_TRUE(st[0].built.oracle);
    for (std::int64_t t = 0; t < cfg.trials; ++t) {
      const double bound = run_trial(cfg, TrialKey{0, 0, t}).metrics[Metric::chord_mean];
      for (std::size_t s = 1; s < st.size(); ++s) {
        const TrialResult r = run_trial(cfg, TrialKey{0, static_cast<std::int32_t>(s), t});
        EXPECT_LE(bound, r.metrics[Metric::chord_mean]) << st[s].label << " trial " << t << " noise " << noise;
        EXPECT_LE(r.metrics[Metric::probe_periods] + r.metrics[Metric::sgd_periods] +
                      r.metrics[Metric::rotation_periods] + r.metrics[Metric::hold_periods],
                  1000);
      }
    }
  }
}

TEST(Strategies, AProbeThatSeesANewTargetEndsTheStep) {
  // Measured-gradient strategies: when a target switch lands on a probe period, the
  // next period acts on the new target at once (a rotation for the hybrid) instead of
  // finishing a gradient that mixes two targets.
  for (const char* s : {"{strategy: hybrid}", "{strategy: hybrid, stabilizer: spsa}"}) {
    const std::string text = fmt::format(
        "experiment: switch\nseed: 5\ntrials: 4\nperiods: 1000\ntraces: [0, 1, 2, 3]\n"
        "scenario:\n  drift: {{plant: paper_arcs}}\n  targets: {{plant: switching}}\nstrategies:\n  - {}\n",
        s);
    const ExperimentConfig cfg = parse_experiment(text, "switch.yaml", registry());
    int checked = 0;
    for (std::int64_t t = 0; t < 4; ++t) {
      const TrialResult r = run_trial(cfg, TrialKey{0, 0, t}, true);
      for (std::size_t i = 1; i + 1 < r.trace.size(); ++i) {
        const bool moved = r.trace[i].target != r.trace[i - 1].target;
        if (!moved || r.trace[i].phase != Phase::probe || r.trace[i].chord < 0.2) continue;
        EXPECT_EQ(r.trace[i + 1].phase, Phase::rotation) << s << " trial " << t << " period " << r.trace[i].period;
        ++checked;
      }
    }
    EXPECT_GT(checked, 20) << s;  // the case happens often in the reference scenario
  }
}

namespace {
long long allocations_for(const std::string& strategy, int periods) {
  return trial_allocations(parse_experiment(alloc_reference_config(strategy, periods), "alloc.yaml", registry()));
}
}  // namespace

TEST(Strategies, NoHeapAllocationPerPeriod) {
  // A trial of 20x the periods makes exactly as many allocations: none per period.
  for (const char* s : {"{strategy: hybrid, stabilizer: spsa}", "{strategy: hybrid, stabilizer: none}",
                        "{strategy: sgd}", "{strategy: sgd, momentum: 0.5, differences: forward}", "{strategy: spsa}",
                        "{strategy: spsa, gains: decaying}", "{strategy: oracle}", "{strategy: hold}"}) {
    const long long short_run = allocations_for(s, 1000), long_run = allocations_for(s, 20000);
    EXPECT_GT(short_run, 0);
    EXPECT_EQ(short_run, long_run) << s;
  }
}
