// The device as a trial sees it (framework/hardware/device_model.hpp): the per-trial
// draw, the drive chain (limits, DAC, lag), bias drift, equivalent settings, and the
// closed loop with each flaw on, through run_trial.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/config/yaml_tree.hpp"
#include "framework/engine/runner.hpp"
#include "framework/engine/trial_factory.hpp"
#include "framework/hardware/device_model.hpp"

using namespace poltrack;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kT = 1e-6;

RandomStream stream(std::uint32_t trial) { return RandomStream(StreamKey{7, 0, trial, Purpose::device}); }

Voltages random_voltages(std::mt19937_64& gen, int stages, double range) {
  std::uniform_real_distribution<double> u(-range, range);
  Voltages v = Voltages::zeros(stages);
  for (int i = 0; i < v.count; ++i) v[i] = u(gen);
  return v;
}

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

// The built-in `linbo3` model of module `o` with `params` (its YAML options), drawn
// from the device stream of `trial` as a trial does.
std::unique_ptr<DeviceModel> linbo3(const DeviceOptions& o, const std::string& params, int stages = 1,
                                    std::uint32_t trial = 0) {
  DeviceModelContext ctx;
  ctx.rng = stream(trial);
  ctx.stages = draw_stages(o, ctx.rng);
  ctx.v_limit = o.v_limit;
  ctx.initial = Voltages::zeros(stages);
  ctx.period_s = kT;
  return registry().devices.build("linbo3", parse_yaml(params, "test"), Where{"test", "device"}).make(ctx);
}

// One trial of the reference scenario's shape with `device` as the device section.
TrialResult run_with_device(const std::string& device, const std::string& strategy = "{strategy: oracle}",
                            int periods = 400) {
  const std::string yaml = "experiment: dm\nseed: 3\ntrials: 1\nperiods: " + std::to_string(periods) +
                           "\nscenario:\n  drift: {plant: paper_arcs}\n  targets: {plant: switching}\n"
                           "  device: " +
                           device + "\nstrategies:\n  - " + strategy + "\n";
  return run_trial(parse_experiment(yaml, "dm.yaml", registry()), TrialKey{0, 0, 0}, true);
}

}  // namespace

TEST(DeviceModel, WithEveryFlawOffIsThePureFunctionBitForBit) {
  DeviceOptions o;
  o.stages = {StageParams{}, StageParams{-9.0, 10.0, 0.3, -0.2}};
  std::mt19937_64 gen(1);
  const Device pure(o.stages, o.v_limit);
  const auto model = linbo3(o, "{}", 2);
  DeviceModel& m = *model;
  EXPECT_EQ(m.drawn().size(), 2u);
  EXPECT_EQ(m.drawn()[1].v0, 10.0);
  for (int i = 0; i < 2000; ++i) {
    const Voltages v = random_voltages(gen, 2, 100.0);
    bool clipped = false;
    const Voltages dac = m.command(v, clipped);
    m.advance(dac);
    const Voltages sat = pure.saturate(v);
    for (int j = 0; j < v.count; ++j) ASSERT_EQ(dac[j], sat[j]);
    const Stokes s = Stokes(0.3, -0.4, 0.866).normalized();
    const Stokes a = m.output(s), b = pure.apply(sat, s);
    ASSERT_EQ(a, b) << "bit for bit, period " << i;
    ASSERT_EQ(m.device().stage(0).va_bias, -0.5) << "biases stay put";
  }
}

// With no flaw the model declares itself pure, and the environment's inline period
// (take_clamped) is command() then advance() bit for bit; with any flaw it does not.
TEST(DeviceModel, ThePureInlinePeriodIsCommandThenAdvance) {
  DeviceOptions o;
  o.stages = {StageParams{}, StageParams{-9.0, 10.0, 0.3, -0.2}};
  const auto inline_model = linbo3(o, "{}", 2), called = linbo3(o, "{}", 2);
  ASSERT_TRUE(inline_model->pure());
  for (const char* flaw : {"{dac_bits: 12}", "{tau: 1.0e-7}", "{bias_drift: 0.1}"})
    EXPECT_FALSE(linbo3(o, flaw, 2)->pure()) << flaw;
  std::mt19937_64 gen(2);
  for (int i = 0; i < 2000; ++i) {
    const Voltages v = random_voltages(gen, 2, 100.0);
    bool clipped_inline = false, clipped_called = false;
    const Voltages got = inline_model->take_clamped(v, clipped_inline);
    called->advance(called->command(v, clipped_called));
    ASSERT_EQ(clipped_inline, clipped_called);
    ASSERT_EQ(got.count, v.count);
    for (int j = 0; j < v.count; ++j) ASSERT_EQ(got[j], called->electrodes()[j]);
    const Stokes s = Stokes(0.3, -0.4, 0.866).normalized();
    ASSERT_EQ(inline_model->output(s), called->output(s));
  }
}

TEST(DeviceModel, ClipsAtTheLimitsAndSaysSo) {
  DeviceOptions o;
  o.v_limit = 20.0;
  const auto model = linbo3(o, "{}");
  const DeviceModel& m = *model;
  Voltages v = Voltages::zeros(1);
  v[0] = 19.9;
  v[1] = -20.0;
  bool clipped = true;
  Voltages d = m.command(v, clipped);
  EXPECT_FALSE(clipped);
  EXPECT_EQ(d[0], 19.9);
  v[1] = -20.5;
  d = m.command(v, clipped);
  EXPECT_TRUE(clipped);
  EXPECT_EQ(d[1], -20.0);
}

TEST(DeviceModel, DacRoundsToItsCodesOverTheRange) {
  const DeviceOptions o;
  const double q = 2.0 * o.v_limit / 256.0;
  const auto model = linbo3(o, "{dac_bits: 8}");
  const DeviceModel& m = *model;
  std::mt19937_64 gen(2);
  double worst = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const Voltages v = random_voltages(gen, 1, 69.0);
    bool clipped = false;
    const Voltages d = m.command(v, clipped);
    for (int j = 0; j < 2; ++j) {
      const double code = d[j] / q;
      ASSERT_EQ(code, std::round(code)) << "an output is a whole code";
      ASSERT_GE(code, -128.0);
      ASSERT_LE(code, 127.0);
      worst = std::max(worst, std::abs(d[j] - v[j]));
    }
  }
  EXPECT_LE(worst, q / 2.0 + 1e-12) << "rounding to the nearest code";
  EXPECT_GT(worst, 0.45 * q) << "and it does round";
  Voltages top = Voltages::zeros(1);
  top[0] = 70.0;
  top[1] = -70.0;
  bool clipped = false;
  const Voltages d = m.command(top, clipped);
  EXPECT_DOUBLE_EQ(d[0], 127.0 * q) << "the top code is v_limit - q";
  EXPECT_DOUBLE_EQ(d[1], -128.0 * q);
}

// A step of the command from 0 to V: e(n T) = V (1 - exp(-n T / tau)).
TEST(DeviceModel, LagFollowsTheFirstOrderStepResponse) {
  for (double tau : {0.3e-6, 1e-6, 7e-6}) {
    const auto model = linbo3(DeviceOptions{}, fmt::format("{{tau: {}}}", tau));
    DeviceModel& m = *model;
    Voltages step = Voltages::zeros(1);
    step[0] = 12.0;
    step[1] = -30.0;
    for (int n = 1; n <= 60; ++n) {
      m.advance(step);
      const double f = 1.0 - std::exp(-n * kT / tau);
      ASSERT_NEAR(m.electrodes()[0], 12.0 * f, 1e-12) << "tau " << tau << ", period " << n;
      ASSERT_NEAR(m.electrodes()[1], -30.0 * f, 1e-12);
    }
  }
}

// Each bias does a random walk: after n periods its change is N(0, sigma^2 n T).
TEST(DeviceModel, BiasesDriftAsARandomWalkOfTheAskedRate) {
  const int trials = 4000, periods = 250;  // bias_drift 2 V/sqrt(s)
  double sum = 0.0, sum2 = 0.0;
  for (int t = 0; t < trials; ++t) {
    const auto model = linbo3(DeviceOptions{}, "{bias_drift: 2.0}", 1, static_cast<std::uint32_t>(t));
    DeviceModel& m = *model;
    for (int n = 0; n < periods; ++n) m.advance(Voltages::zeros(1));
    for (double d : {m.device().stage(0).va_bias + 0.5, m.device().stage(0).vc_bias - 0.5}) {
      sum += d;
      sum2 += d * d;
    }
  }
  const double n = 2.0 * trials, var = sum2 / n, expected = 4.0 * periods * kT;
  EXPECT_NEAR(var / expected, 1.0, 0.06) << "variance of the change";  // 5 sd of the estimate is 0.056
  EXPECT_NEAR(sum / n, 0.0, 4.0 * std::sqrt(expected / n));
}

TEST(DeviceModel, SpreadDrawsUniformlyAboutTheNominalPerTrial) {
  DeviceOptions o;
  o.spread = {1.0, 0.5, 0.2, 0.0};
  const StageParams nominal;
  double lo = HUGE_VAL, hi = -HUGE_VAL, mean = 0.0, m2 = 0.0;
  const int n = 20000;
  for (int t = 0; t < n; ++t) {
    RandomStream rng = stream(static_cast<std::uint32_t>(t));
    const StageParams p = draw_stages(o, rng)[0];
    ASSERT_LE(std::abs(p.v0 - nominal.v0), 0.5);
    ASSERT_LE(std::abs(p.va_bias - nominal.va_bias), 0.2);
    ASSERT_EQ(p.vc_bias, nominal.vc_bias) << "no spread: the nominal value";
    const double d = p.v_pi - nominal.v_pi;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    mean += d / n;
    m2 += d * d / n;
  }
  EXPECT_GE(lo, -1.0);
  EXPECT_LE(hi, 1.0);
  EXPECT_LT(lo, -0.999);
  EXPECT_GT(hi, 0.999);
  EXPECT_NEAR(mean, 0.0, 0.02);
  EXPECT_NEAR(m2, 1.0 / 3.0, 0.01) << "variance of U(-1, 1)";
}

// With every stage but one at zero retardation (its electrodes at its biases), a
// module of N stages is that one stage, wherever it sits.
TEST(DeviceModel, StagesAtZeroRetardationLeaveTheSingleStage) {
  const StageParams a{-10.5, 9.5, -0.5, 0.5}, b{-8.0, 11.0, 0.7, -0.3}, c{-12.0, 7.5, 0.1, 0.9};
  std::mt19937_64 gen(3);
  for (int active = 0; active < 3; ++active) {
    std::vector<StageParams> stages = {a, b, c};
    const Device module(stages, 70.0);
    const Device single({stages[static_cast<std::size_t>(active)]}, 70.0);
    double worst = 0.0;
    for (int i = 0; i < 5000; ++i) {
      const Voltages one = random_voltages(gen, 1, 60.0);
      Voltages v = Voltages::zeros(3);
      for (int k = 0; k < 3; ++k) module.drive(k, 0.0, 0.0, v);
      v[2 * active] = one[0];
      v[2 * active + 1] = one[1];
      const Stokes s = Stokes(1.0, 2.0, -0.5).normalized();
      worst = std::max(worst, (module.apply(v, s) - single.apply(one, s)).norm());
    }
    EXPECT_LT(worst, 1e-13) << "active stage " << active + 1;
  }
}

TEST(Device, ShortestEquivalentKeepsTheRotationWithinHalfATurn) {
  const Device dev({StageParams{}}, 70.0);
  std::mt19937_64 gen(4);
  double worst = 0.0;
  for (int i = 0; i < 20000; ++i) {
    Voltages v = random_voltages(gen, 1, 70.0);
    if (i % 5 == 0) dev.drive(0, 2.0 * kPi * (i % 7) / 7.0, 0.5, v);  // exactly half a turn
    const Voltages w = [&] {
      Voltages x = v;
      dev.shortest_equivalent(0, x);
      return x;
    }();
    const double n = dev.retardation(0, w.va(0), w.vc(0)).norm();
    ASSERT_LE(n, kPi + 1e-9);
    const Eigen::Quaterniond p = dev.rotation(v), q = dev.rotation(w);
    worst = std::max(worst, 1.0 - std::abs(p.dot(q)));
    if (dev.retardation(0, v.va(0), v.vc(0)).norm() <= kPi) {
      ASSERT_EQ(v[0], w[0]) << "already shortest: unchanged";
    }
  }
  EXPECT_LT(worst, 1e-12) << "the same rotation";
  Voltages nan = Voltages::zeros(1);
  nan[0] = std::nan("");
  dev.shortest_equivalent(0, nan);
  EXPECT_TRUE(std::isnan(nan[0])) << "a non-finite setting is left to the caller";
  Voltages bias = Voltages::zeros(1);
  dev.drive(0, 0.0, 0.0, bias);
  const Voltages before = bias;
  dev.shortest_equivalent(0, bias);
  EXPECT_EQ(bias[0], before[0]) << "zero retardation is defined";
}

TEST(Device, EquivalentJumpIsTheResetNotAnyLargeMove) {
  const Device dev({StageParams{}}, 70.0);
  std::mt19937_64 gen(5);
  int resets = 0;
  for (int i = 0; i < 5000; ++i) {
    Voltages v = Voltages::zeros(1);
    std::uniform_real_distribution<double> alpha(-kPi, kPi), delta(0.55, 1.2);
    dev.drive(0, alpha(gen), delta(gen), v);  // more than half a turn
    Voltages w = v;
    dev.shortest_equivalent(0, w);
    resets += dev.equivalent_jump(v, w);
    Voltages other = Voltages::zeros(1);
    dev.drive(0, alpha(gen) + kPi / 2, 0.5, other);
    ASSERT_FALSE(dev.equivalent_jump(v, v)) << "no move, no jump";
  }
  EXPECT_EQ(resets, 5000);
  Voltages a = Voltages::zeros(1), b = Voltages::zeros(1);
  dev.drive(0, 0.0, 0.45, a);
  dev.drive(0, kPi / 2, 0.45, b);  // a move of about 4 rad of retardation to another rotation
  EXPECT_FALSE(dev.equivalent_jump(a, b));
  dev.drive(0, 0.0, 0.01, b);
  EXPECT_FALSE(dev.equivalent_jump(a, b)) << "a small move";
}

TEST(DeviceModelLoop, ClippedPeriodsAreCounted) {
  const TrialResult wide = run_with_device("{v_limit: 70}", "{strategy: sgd, start: random, start_range: 60}");
  const TrialResult narrow = run_with_device("{v_limit: 4}", "{strategy: sgd, start: random, start_range: 60}");
  EXPECT_EQ(wide.metrics[Metric::clipped_periods], 0.0);
  EXPECT_GT(narrow.metrics[Metric::clipped_periods], 0.0);
  EXPECT_LE(narrow.metrics[Metric::v_max], 4.0);
  EXPECT_GE(narrow.metrics[Metric::v_min], -4.0);
}

// The oracle sets exact voltages one period late; with a lag the electrodes are still
// on their way when the output is measured, and the error shows it.
TEST(DeviceModelLoop, LagShowsInTheErrorAfterEachJump) {
  const TrialResult instant = run_with_device("{tau: 0}");
  const TrialResult slow = run_with_device("{tau: 1.0e-6}");
  const TrialResult fast = run_with_device("{tau: 1.0e-8}");
  EXPECT_GT(slow.metrics[Metric::chord_mean], 1.5 * instant.metrics[Metric::chord_mean]);
  EXPECT_NEAR(fast.metrics[Metric::chord_mean], instant.metrics[Metric::chord_mean],
              1e-6 * instant.metrics[Metric::chord_mean])
      << "tau = T/100 leaves exp(-100) of a step";
  // After a target change the oracle's second period lands; with tau = T it is still
  // e^-1 of the way short.
  int later_worse = 0, changes = 0;
  for (std::size_t i = 1; i + 1 < slow.trace.size(); ++i)
    if (slow.trace[i].target != slow.trace[i - 1].target) {
      ++changes;
      later_worse += slow.trace[i + 1].chord > instant.trace[i + 1].chord + 1e-3;
    }
  EXPECT_GT(changes, 5);
  EXPECT_EQ(later_worse, changes);
}

TEST(DeviceModelLoop, DacStepsAreWhatTheDeviceReceives) {
  const TrialResult r = run_with_device("{dac_bits: 6}", "{strategy: hybrid}");
  const double q = 140.0 / 64.0;
  for (const TraceRow& row : r.trace)
    for (int j = 0; j < row.applied.count; ++j) ASSERT_EQ(row.applied[j] / q, std::round(row.applied[j] / q));
}

TEST(DeviceModelLoop, TrueParametersAreDrawnPerTrialAndReported) {
  const std::string yaml =
      "experiment: dm\nseed: 3\ntrials: 2\nperiods: 10\nscenario:\n  drift: {plant: static}\n"
      "  targets: {plant: fixed}\n  device: {spread: {v_pi: 1, v0: 1, va_bias: 0.5, vc_bias: 0.5}}\n"
      "  calibration: {error_mean: 0.25, error_sd: 0}\nstrategies:\n  - {strategy: hold}\n";
  const ExperimentConfig cfg = parse_experiment(yaml, "dm.yaml", registry());
  std::vector<double> v_pi;
  for (std::int64_t t = 0; t < 2; ++t) {
    const TrialResult r = run_trial(cfg, TrialKey{0, 0, t}, false);
    double got = NAN;
    for (const auto& [name, value] : r.properties)
      if (name == "device_v_pi_s1") got = value;
    ASSERT_TRUE(std::isfinite(got));
    EXPECT_LE(std::abs(got + 10.5), 1.0);
    EXPECT_DOUBLE_EQ(r.estimated[0].v_pi, got + 0.25) << "the estimate is the drawn truth plus the error";
    v_pi.push_back(got);
  }
  EXPECT_NE(v_pi[0], v_pi[1]);
}

namespace {
// The message refusing a configuration with this device section and one strategy (line 7), or "accepted".
std::string config_error(const std::string& device, const std::string& strategy = "{strategy: hold}") {
  try {
    parse_experiment("experiment: dm\nscenario:\n  drift: {plant: static}\n  targets: {plant: fixed}\n  device: " +
                         device + "\nstrategies:\n  - " + strategy + "\n",
                     "dm.yaml", registry());
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}
}  // namespace

TEST(DeviceModelConfig, BadValuesAreNamedWithTheirKey) {
  EXPECT_NE(config_error("{dac_bits: 33}").find("dm.yaml:5:"), std::string::npos) << config_error("{dac_bits: 33}");
  EXPECT_NE(config_error("{dac_bits: 33}").find("scenario.device.dac_bits"), std::string::npos);
  EXPECT_NE(config_error("{tau: -1e-6}").find("scenario.device.tau"), std::string::npos);
  EXPECT_NE(config_error("{bias_drift: .nan}").find("scenario.device.bias_drift"), std::string::npos);
  const std::string wide = config_error("{spread: {v0: 9.5}}");
  EXPECT_NE(wide.find("scenario.device.spread.v0"), std::string::npos) << wide;
  EXPECT_NE(wide.find("could draw |v0| < 1e-3 V"), std::string::npos) << wide;
  EXPECT_NE(config_error("{spread: {vpi: 1}}").find("did you mean 'v_pi'"), std::string::npos)
      << config_error("{spread: {vpi: 1}}");
  EXPECT_EQ(config_error("{spread: {v_pi: 1, v0: 1}, dac_bits: 12, tau: 1e-7, bias_drift: 0.01}"), "accepted");
}

namespace {
// A two-stage device whose second stage starts (and, undriven, stays) at a
// retardation far from zero.
constexpr const char* kTwoStages =
    "{stages: [{v_pi: -10.5, v0: 9.5, va_bias: -0.5, vc_bias: 0.5}, {v_pi: -9.0, v0: 10.0, va_bias: 0.3, "
    "vc_bias: -0.2}], initial: [0, 0, 4.0, -6.0]}";

TrialResult run_static(const std::string& device, const std::string& strategy, int periods = 60) {
  const std::string yaml = "experiment: dm\nseed: 5\ntrials: 1\nperiods: " + std::to_string(periods) +
                           "\nscenario:\n  start_sop: [0.6, 0, 0.8]\n  drift: {plant: static}\n"
                           "  targets: {plant: fixed, state: [0, 1, 0]}\n  device: " +
                           device + "\n  calibration: {error_mean: 0, error_sd: 0}\nstrategies:\n  - " + strategy +
                           "\n";
  return run_trial(parse_experiment(yaml, "dm.yaml", registry()), TrialKey{0, 0, 0}, true);
}
}  // namespace

TEST(DrivenStages, UndrivenStagesHoldTheirInitialVoltages) {
  const TrialResult one = run_static(kTwoStages, "{strategy: sgd, driven_stages: 1}");
  const TrialResult both = run_static(kTwoStages, "{strategy: sgd}");
  bool second_moved = false;
  for (const TraceRow& row : one.trace) {
    ASSERT_EQ(row.applied.count, 4);
    ASSERT_EQ(row.applied[2], 4.0) << "period " << row.period;
    ASSERT_EQ(row.applied[3], -6.0) << "period " << row.period;
  }
  for (const TraceRow& row : both.trace) second_moved = second_moved || row.applied[2] != 4.0;
  EXPECT_TRUE(second_moved) << "sgd drives every stage by default";
}

// The rotation step aims the first stage at the target as the held later stages
// see it: with a still input, exact parameters and an exact polarimeter, the second
// period is on target (chord ~ 1e-16) whatever the second stage holds.
TEST(DrivenStages, RotationStepThroughHeldLaterStagesLandsOnTarget) {
  for (const char* strategy : {"{strategy: hybrid, stabilizer: none}", "{strategy: oracle}"}) {
    const TrialResult r = run_static(kTwoStages, strategy);
    ASSERT_GE(r.trace.size(), 3u);
    EXPECT_GT(r.trace[0].chord, 0.5) << strategy;
    for (std::size_t i = 2; i < r.trace.size(); ++i) ASSERT_LT(r.trace[i].chord, 1e-9) << strategy << " row " << i;
    EXPECT_EQ(r.trace.back().applied[2], 4.0);
  }
}

TEST(DrivenStages, ConfigRefusesMoreStagesThanTheStrategyOrTheDeviceHas) {
  auto error = [](const std::string& strategy) { return config_error(kTwoStages, strategy); };
  const std::string hybrid = error("{strategy: hybrid, driven_stages: 2}");
  EXPECT_NE(hybrid.find("dm.yaml:7:"), std::string::npos) << hybrid;
  EXPECT_NE(hybrid.find("strategies[0].driven_stages"), std::string::npos) << hybrid;
  EXPECT_NE(hybrid.find("drives at most 1 stage"), std::string::npos) << hybrid;
  const std::string sgd = error("{strategy: sgd, driven_stages: 3}");
  EXPECT_NE(sgd.find("the device has 2"), std::string::npos) << sgd;
  EXPECT_NE(error("{strategy: sgd, driven_stages: 0}").find("driven_stages"), std::string::npos);
  EXPECT_EQ(error("{strategy: nlopt, driven_stages: 2}"), "accepted");
  EXPECT_EQ(error("{strategy: hybrid}"), "accepted") << "the hybrid's default is its one stage";
}

// SGD started near the driver's limit: the reset moves the stage to its equivalent
// setting of least retardation (a counted jump), stays inside the range and
// converges; without it the voltages end clamped at the limit (measured: chord 1.3
// against 0.06).
TEST(DrivenStages, ResetKeepsAGradientTrackerInsideTheLimits) {
  const std::string device =
      "{stages: [{v_pi: -10.5, v0: 9.5, va_bias: -0.5, vc_bias: 0.5}], v_limit: 70, initial: [66, 67]}";
  // The hybrid with eps 2 never takes a rotation step: its stabilizer alone.
  for (const std::string strategy : {"strategy: sgd", "strategy: spsa", "strategy: hybrid, eps: 2"}) {
    const TrialResult reset = run_static(device, "{" + strategy + "}", 1000);
    const TrialResult off = run_static(device, "{" + strategy + ", reset_at: 0}", 1000);
    EXPECT_GE(reset.metrics[Metric::jump_periods], 1.0) << strategy;
    EXPECT_EQ(reset.metrics[Metric::clipped_periods], 0.0) << strategy;
    EXPECT_LT(reset.trace.back().applied[0], 0.9 * 70.0) << strategy;
    EXPECT_LT(reset.metrics[Metric::track_chord_p50], 0.1) << strategy << ": the dither of its probes and steps";
    EXPECT_EQ(off.metrics[Metric::jump_periods], 0.0) << strategy;
    EXPECT_GT(off.metrics[Metric::clipped_periods], 100.0) << strategy << ": its probes reach past the limit";
    EXPECT_GT(off.metrics[Metric::track_chord_p50], 10.0 * reset.metrics[Metric::track_chord_p50])
        << strategy << ": clamped at the limit, its gradient is lost";
  }
}

namespace {
// A device model from outside the built-ins: a driver whose gain is `gain` instead of 1
// (it puts out gain * the command), as a plugin would register it.
struct GainOptions {
  double gain = 0.5;
};
class GainDriver final : public DeviceModel {
 public:
  GainDriver(const GainOptions& o, const DeviceModelContext& ctx) : DeviceModel(ctx), gain_(o.gain) {}
  Voltages command(const Voltages& v, bool& clipped) const override {
    Voltages out = v;
    for (int i = 0; i < out.count; ++i) out[i] *= gain_;
    return DeviceModel::command(out, clipped);
  }

 private:
  double gain_;
};

const Registry& registry_with_gain_driver() {
  static const Registry r = [] {
    Registry x = make_registry();
    Schema<GainOptions> s;
    s.number("gain", &GainOptions::gain, "1", "the driver's gain", positive());
    x.devices.add(make_plugin<DeviceModel>(
        "gain_driver", "a driver of the wrong gain", s,
        [](const GainOptions& o, const DeviceModelContext& ctx) { return std::make_unique<GainDriver>(o, ctx); }));
    return x;
  }();
  return r;
}

ExperimentConfig with_device(const std::string& device, const Registry& reg) {
  return parse_experiment(
      "experiment: dm\nseed: 3\ntrials: 1\nperiods: 300\nscenario:\n  drift: {plant: paper_arcs}\n"
      "  targets: {plant: switching}\n  device: " +
          device + "\nstrategies:\n  - {strategy: oracle}\n",
      "dm.yaml", reg);
}
}  // namespace

TEST(DeviceModelSeam, AModelFromOutsideTheBuiltInsDrivesTheTrial) {
  const Registry& reg = registry_with_gain_driver();
  const TrialResult ideal = run_trial(with_device("{model: linbo3}", reg), TrialKey{0, 0, 0}, true);
  const TrialResult same = run_trial(with_device("{model: gain_driver, gain: 1}", reg), TrialKey{0, 0, 0}, true);
  const TrialResult half = run_trial(with_device("{model: gain_driver, gain: 0.5}", reg), TrialKey{0, 0, 0}, true);
  EXPECT_EQ(same.metrics[Metric::chord_mean], ideal.metrics[Metric::chord_mean]) << "gain 1 is the ideal driver";
  // A model that does not declare itself pure is driven through its own command().
  EXPECT_GT(half.metrics[Metric::chord_mean], 3.0 * ideal.metrics[Metric::chord_mean])
      << "the oracle's voltages reach the electrodes halved";
  for (std::size_t i = 1; i < half.trace.size(); ++i)
    ASSERT_LE(std::abs(half.trace[i].applied[0]), 0.5 * 70.0 + 1e-12) << "what the device received";
}

TEST(DeviceModelSeam, ModelNamesAndParametersAreChecked) {
  const Registry& reg = registry_with_gain_driver();
  auto error = [&](const std::string& device) {
    try {
      with_device(device, reg);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string unknown = error("{model: linbo}");
  EXPECT_NE(unknown.find("scenario.device.model"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("did you mean 'linbo3'"), std::string::npos) << unknown;
  EXPECT_NE(error("{model: gain_driver, gain: -1}").find("scenario.device.gain"), std::string::npos);
  const std::string foreign = error("{model: gain_driver, tau: 1e-7}");
  EXPECT_NE(foreign.find("scenario.device.tau"), std::string::npos) << "tau belongs to linbo3: " << foreign;
  EXPECT_EQ(error("{model: gain_driver, gain: 2, v_limit: 50}"), "accepted");
}

// The data sheet a strategy starts from is the configured device plus datasheet_sd
// N(0, 1) per parameter: over many trials its error has that mean and spread, none is
// the truth, and a wild spread never gives a zero or sign-flipped v_pi or v0.
TEST(Datasheet, IsDrawnAwayFromTheTruth) {
  DeviceOptions o;
  o.stages = {StageParams{-10.5, 9.5, -0.5, 0.5}};
  double sum = 0.0, squares = 0.0;
  const int n = 4000;
  for (int t = 0; t < n; ++t) {
    RandomStream rng(StreamKey{3, 0, static_cast<std::uint32_t>(t), Purpose::datasheet});
    const StageParams d = datasheet_stages(o, rng).front();
    for (double e : {d.v_pi + 10.5, d.v0 - 9.5, d.va_bias + 0.5, d.vc_bias - 0.5}) {
      EXPECT_NE(e, 0.0);
      sum += e;
      squares += e * e;
    }
  }
  EXPECT_NEAR(sum / (4 * n), 0.0, 0.02);
  EXPECT_NEAR(std::sqrt(squares / (4 * n)), 0.5, 0.02);
  o.datasheet_sd = 0.0;
  RandomStream rng(StreamKey{3, 0, 0, Purpose::datasheet});
  EXPECT_EQ(datasheet_stages(o, rng).front().v_pi, -10.5) << "0 is the configured device";
  o.datasheet_sd = 100.0;
  for (int t = 0; t < 200; ++t) {
    const StageParams d = datasheet_stages(o, rng).front();
    EXPECT_LE(d.v_pi, -1.05);
    EXPECT_GE(d.v0, 0.95);
  }
}
