// The continuous-time error through a hold (framework/loop/hold_error.hpp) against the
// closed forms of a steady rotation, against a fine reference quadrature for random
// targets, in its degenerate cases; and in whole trials: a stepped plant's holds equal
// its samples, and on a steady rotation the two oracles sit where the time contract of
// docs/design.md puts them.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/core/rotation.hpp"
#include "framework/engine/runner.hpp"
#include "framework/loop/hold_error.hpp"

using namespace poltrack;

namespace {

constexpr std::array<double, 2> kThresholds{0.1, 0.01};

// A steady rotation by phi over the hold about `axis`, from s0, seen against `target`.
struct Rotation {
  Stokes axis, s0, target;
  double phi;
  Stokes at(double f) const { return rotation_from_vector(axis * (phi * f)) * s0; }
  std::vector<double> chord_sq(int n) const {
    std::vector<double> q(static_cast<std::size_t>(n) + 1);
    for (int i = 0; i <= n; ++i)
      q[static_cast<std::size_t>(i)] = (at(static_cast<double>(i) / n) - target).squaredNorm();
    return q;
  }
};

// The time average of the chord, its largest value, the mean power and the shares above
// the thresholds by a midpoint rule on a million sub-intervals.
HoldError fine(const Rotation& r) {
  constexpr int kN = 1000000;
  HoldError e;
  double chord = 0.0, power = 0.0, above0 = 0.0, above1 = 0.0, peak = 0.0;
  for (int i = 0; i < kN; ++i) {
    const Stokes s = r.at((i + 0.5) / kN);
    const double c = (s - r.target).norm();
    chord += c;
    power += 0.5 * (1.0 + s.dot(r.target));
    above0 += c > kThresholds[0];
    above1 += c > kThresholds[1];
    peak = std::max(peak, c);
  }
  e.mean_chord = chord / kN;
  e.mean_power = power / kN;
  e.frac_above = {above0 / kN, above1 / kN};
  e.max_chord = std::max({peak, (r.at(0) - r.target).norm(), (r.at(1) - r.target).norm()});
  return e;
}

Stokes random_unit(std::mt19937_64& g) {
  std::normal_distribution<double> n;
  return Stokes(n(g), n(g), n(g)).normalized();
}

}  // namespace

// A target on the rotation's own circle at the fraction f0 of the hold: the chord is
// 2 sin(beta) |sin(phi (f - f0) / 2)|, whose time average is
// (4 sin(beta) / phi) (2 - cos(phi f0 / 2) - cos(phi (1 - f0) / 2)).
TEST(HoldError, SteadyRotationMatchesItsClosedForm) {
  std::mt19937_64 g(30);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst_small = 0.0, worst_large = 0.0, worst_16 = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    Rotation r;
    r.axis = random_unit(g);
    r.s0 = random_unit(g);
    const double f0 = trial % 10 == 0 ? 0.0 : trial % 10 == 1 ? 1.0 : trial % 10 == 2 ? 0.5 : u(g);
    r.phi = trial % 2 == 0 ? 0.3 * u(g) + 1e-6 : std::numbers::pi / 2 * u(g) + 1e-6;
    r.target = r.at(f0);
    const double sin_beta = r.axis.cross(r.s0).norm();
    const double exact =
        4.0 * sin_beta / r.phi * (2.0 - std::cos(r.phi * f0 / 2.0) - std::cos(r.phi * (1.0 - f0) / 2.0));
    const HoldError e = integrate_hold(r.chord_sq(8), kThresholds), fine = integrate_hold(r.chord_sq(16), kThresholds);
    ASSERT_TRUE(std::isfinite(e.mean_chord));
    if (exact < 1e-9) continue;
    const double rel = std::abs(e.mean_chord - exact) / exact;
    (r.phi <= 0.3 ? worst_small : worst_large) = std::max(r.phi <= 0.3 ? worst_small : worst_large, rel);
    worst_16 = std::max(worst_16, std::abs(fine.mean_chord - exact) / exact);
  }
  EXPECT_LT(worst_small, 2e-4) << "the stated error for phi <= 0.3 rad";
  EXPECT_LT(worst_large, 4e-3) << "phi up to pi/2";
  EXPECT_LT(worst_16, std::max(worst_small, worst_large) / 3.0) << "twice the intervals: about a quarter the error";
}

// Where the target is anywhere: the mean chord, the power, the largest chord and the
// shares above the thresholds against the fine reference.
TEST(HoldError, RandomTargetsAgreeWithAFineQuadrature) {
  std::mt19937_64 g(31);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    Rotation r;
    r.axis = random_unit(g);
    r.s0 = random_unit(g);
    r.phi = 0.5 * u(g);
    // Near the path half of the time, so that the chord comes close to zero within the hold.
    r.target = trial % 2 == 0 ? random_unit(g) : (r.at(u(g)) + 0.02 * random_unit(g)).normalized();
    const HoldError e = integrate_hold(r.chord_sq(8), kThresholds), ref = fine(r);
    EXPECT_NEAR(e.mean_chord, ref.mean_chord, 2e-4 * ref.mean_chord + 1e-7) << trial;
    EXPECT_NEAR(e.mean_power, ref.mean_power, 1e-6) << trial;
    EXPECT_LE(e.max_chord, ref.max_chord + 1e-12) << trial;
    EXPECT_GE(e.max_chord, ref.max_chord - r.phi / 8.0) << "at most the path's step below the true largest";
    for (std::size_t i = 0; i < 2; ++i)
      EXPECT_NEAR(e.frac_above[i], ref.frac_above[i], 0.02) << trial << " threshold " << kThresholds[i];
  }
}

// A still output at the target, opposite it, and beyond by a rounding: finite and
// defined; integrate_hold on equal chords is still_hold.
TEST(HoldError, DegenerateHoldsAreFiniteAndDefined) {
  for (const double chord : {0.0, 1e-9, 0.3, 2.0, 2.0 + 1e-15}) {
    const std::vector<double> q(9, chord * chord);
    const HoldError a = integrate_hold(q, kThresholds), b = still_hold(chord, kThresholds);
    EXPECT_NEAR(a.mean_chord, b.mean_chord, 1e-12) << chord;
    EXPECT_NEAR(a.max_chord, b.max_chord, 1e-12) << chord;
    EXPECT_NEAR(a.mean_power, b.mean_power, 1e-12) << chord;
    EXPECT_EQ(a.frac_above, b.frac_above) << chord;
    EXPECT_GE(b.mean_power, 0.0);
    EXPECT_LE(b.mean_power, 1.0);
  }
  EXPECT_EQ(still_hold(0.0, kThresholds).mean_power, 1.0);
  EXPECT_EQ(still_hold(2.0, kThresholds).mean_power, 0.0);
  // Two sub-intervals, the fewest, with the chord touching zero between nodes.
  const HoldError two = integrate_hold(std::vector<double>{0.01, 0.0025, 0.0}, kThresholds);
  EXPECT_TRUE(std::isfinite(two.mean_chord));
  EXPECT_NEAR(two.mean_chord, 0.05, 1e-12) << "a chord linear from 0.1 to 0: its parabola is exact";
  EXPECT_NEAR(two.frac_above[1], 0.9, 1e-12) << "above 0.01 for 0.9 of the hold";
  EXPECT_NEAR(two.frac_above[0], 0.0, 1e-12);
}

namespace {

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

ExperimentConfig experiment(const std::string& drift, const std::vector<std::string>& strategies,
                            const std::string& device = "{}") {
  std::string yaml = "experiment: hold\nseed: 4\ntrials: 1\nperiods: 400\nscenario:\n  drift: " + drift +
                     "\n  targets: {plant: fixed}\n  polarimeter: {noise_deg: 0}\n  device: " + device +
                     "\n  calibration: {error_mean: 0, error_sd: 0}\nstrategies:\n";
  for (const std::string& s : strategies) yaml += "  - " + s + "\n";
  return parse_experiment(yaml, "hold.yaml", registry());
}

}  // namespace

// The paper's drift steps right after a reading: every hold is its closing sample.
TEST(HoldErrorInTrials, ASteppedPlantsHoldsAreItsSamples) {
  const ExperimentConfig cfg = experiment("{plant: paper_arcs}", {"{strategy: hybrid}"});
  const TrialResult r = run_trial(cfg, TrialKey{0, 0, 0});
  EXPECT_DOUBLE_EQ(r.metrics[Metric::time_chord_mean], r.metrics[Metric::chord_mean]);
  EXPECT_DOUBLE_EQ(r.metrics[Metric::time_chord_max], r.metrics[Metric::chord_max]);
  EXPECT_NEAR(r.metrics[Metric::time_penalty_db_mean], r.metrics[Metric::penalty_db_mean], 1e-9);
  EXPECT_DOUBLE_EQ(r.metrics[Metric::time_frac1], r.metrics[Metric::frac_chord_gt_0p1]);
}

// A great circle at r = 10^5 rad/s, T = 1 us (phi = rT = 0.1 rad a period). The
// clairvoyant oracle sets each hold's output to the input at its end and the
// latency-limited one to the input at its start, so both see the chord between two
// points phi apart moving to zero (or from it): (4/phi)(1 - cos(phi/2)) = 0.04998 on
// average, rT/2 to first order, while their sampled chords are 0 and phi.
TEST(HoldErrorInTrials, BothOraclesSitAtHalfTheMotionOfAPeriod) {
  const ExperimentConfig cfg =
      experiment("{plant: scrambler, rate: 1.0e5, precession: 0}",
                 {"{strategy: oracle, lookahead: 1, label: clairvoyant}", "{strategy: oracle}", "{strategy: hybrid}"});
  const double phi = 0.1, expected = 4.0 / phi * (1.0 - std::cos(phi / 2.0));
  const TrialResult clairvoyant = run_trial(cfg, TrialKey{0, 0, 0}), oracle = run_trial(cfg, TrialKey{0, 1, 0}),
                    hybrid = run_trial(cfg, TrialKey{0, 2, 0});
  EXPECT_NEAR(clairvoyant.metrics[Metric::time_track_chord_p50], expected, 1e-4 * expected);
  EXPECT_NEAR(oracle.metrics[Metric::time_track_chord_p50], expected, 1e-4 * expected);
  EXPECT_LT(clairvoyant.metrics[Metric::track_chord_p50], 1e-6);
  EXPECT_NEAR(oracle.metrics[Metric::track_chord_p50], 2.0 * std::sin(phi / 2.0), 1e-3);
  EXPECT_GT(hybrid.metrics[Metric::time_track_chord_mean], 0.99 * expected) << "no strategy holds below the oracles";
}

// With a lag the electrodes move within the period, so the hold's error is not the
// instant's; without one, a still plant's holds are its samples.
TEST(HoldErrorInTrials, ALaggingDeviceMovesWithinThePeriod) {
  const ExperimentConfig still = experiment("{plant: static}", {"{strategy: hybrid}"});
  const ExperimentConfig lag = experiment("{plant: static}", {"{strategy: hybrid}"}, "{model: linbo3, tau: 1.0e-6}");
  const TrialResult a = run_trial(still, TrialKey{0, 0, 0}), b = run_trial(lag, TrialKey{0, 0, 0});
  EXPECT_DOUBLE_EQ(a.metrics[Metric::time_chord_mean], a.metrics[Metric::chord_mean]);
  EXPECT_GT(std::abs(b.metrics[Metric::time_chord_mean] - b.metrics[Metric::chord_mean]),
            0.01 * b.metrics[Metric::chord_mean]);
}

// The zero-order-hold bound aims at the middle of each hold: on a great circle at
// phi = rT per period its time-averaged chord is (8 / phi)(1 - cos(phi / 4)) = 0.024997
// at 100 krad/s and 1 us, half the oracles'.
TEST(ZohBound, AimsAtTheMiddleOfEachHold) {
  const ExperimentConfig cfg = experiment("{plant: scrambler, rate: 1.0e5, precession: 0}", {"{strategy: zoh}"});
  const double phi = 0.1, expected = 8.0 / phi * (1.0 - std::cos(phi / 4.0));
  const TrialResult z = run_trial(cfg, TrialKey{0, 0, 0});
  EXPECT_NEAR(z.metrics[Metric::time_track_chord_p50], expected, 2e-3 * expected);
  EXPECT_NEAR(z.metrics[Metric::track_chord_p50], 2.0 * std::sin(phi / 4.0), 1e-3) << "half a period from its sample";
  EXPECT_TRUE(z.oracle_used);
}

// On a device without lag no strategy has a lower time-averaged chord than `zoh` on the
// same trials: every strategy the registry has (its defaults, and both oracles) on four
// plants that move within the period (a scrambler at 1 rad a period among them), with noise
// and with target changes, 3 trials each.
TEST(ZohBound, NoStrategyBeatsItWithoutLag) {
  std::vector<std::string> strategies{"{strategy: zoh}"};
  for (const std::string& name : registry().strategies.names())
    if (name != "zoh") strategies.push_back("{strategy: " + name + "}");
  strategies.push_back("{strategy: oracle, lookahead: 1, label: clairvoyant}");
  for (const char* drift : {"{plant: scrambler, rate: 1.0e5}", "{plant: scrambler, rate: 1.0e6, precession: 0.2}",
                            "{plant: random_walk, linewidth: 1.0e4}",
                            "{plant: birefringence, rms_speed: 1.0e5, tau: 1.0e-4}", "{plant: lightning}"}) {
    std::string yaml = std::string("experiment: zoh\nseed: 8\ntrials: 3\nperiods: 300\nscenario:\n  drift: ") + drift +
                       "\n  targets: {plant: switching, every: 50}\n  polarimeter: {noise_deg: 0.25}\nstrategies:\n";
    for (const std::string& s : strategies) yaml += "  - " + s + "\n";
    const ExperimentConfig cfg = parse_experiment(yaml, "zoh.yaml", registry());
    for (std::int64_t trial = 0; trial < 3; ++trial) {
      const double bound = run_trial(cfg, TrialKey{0, 0, trial}).metrics[Metric::time_chord_mean];
      for (std::size_t k = 1; k < strategies.size(); ++k) {
        const TrialResult r = run_trial(cfg, TrialKey{0, static_cast<std::int32_t>(k), trial});
        EXPECT_GE(r.metrics[Metric::time_chord_mean], bound * (1.0 - 1e-3))
            << drift << " " << cfg.points[0].strategies[k].label << " trial " << trial;
      }
    }
  }
}

// The latency-limited oracle sees the truth only as of its newest reading: with a
// polarimeter latency of 3 periods it aims where the input was 4 periods before the end
// of the hold its voltages act in.
TEST(ZohBound, TheLatencyLimitedOracleSeesThroughThePolarimetersLatency) {
  const std::string yaml =
      "experiment: lat\nseed: 4\ntrials: 1\nperiods: 400\nscenario:\n  drift: {plant: scrambler, rate: 1.0e5, "
      "precession: 0}\n  targets: {plant: fixed}\n  polarimeter: {latency: 3}\nstrategies:\n  - {strategy: oracle}\n"
      "  - {strategy: zoh}\n";
  const ExperimentConfig cfg = parse_experiment(yaml, "lat.yaml", registry());
  const TrialResult o = run_trial(cfg, TrialKey{0, 0, 0}), z = run_trial(cfg, TrialKey{0, 1, 0});
  EXPECT_NEAR(o.metrics[Metric::track_chord_p50], 2.0 * std::sin(2.0 * 0.1), 0.012 * 0.4)
      << "within the percentile bins";
  EXPECT_LT(z.metrics[Metric::time_track_chord_p50], 0.026) << "the bound reads the truth directly";
}

namespace {

double breakdown_speed(const TrialResult& r) {
  for (const auto& [name, value] : r.properties)
    if (name == "drift_breakdown_speed") return value;
  return std::nan("");
}

}  // namespace

// The breakdown speed judges the time-averaged chord's moving mean over 100 periods:
// for the zoh bound, whose chord on a great circle is (8 / phi)(1 - cos(phi / 4)), it
// is where that reaches 0.1, phi = 0.4003 rad a period: 400.3 krad/s at 1 us. Two ramps
// (20 krad/s to 1 and to 2 Mrad/s over 20000 periods) and three precessions agree on it
// within 2%; so they do for `predictive`, 0.25 deg noise and all (within 5%).
TEST(BreakdownSpeed, IndependentOfTheRampsSlopeAndTheScramblersPrecession) {
  std::vector<double> zoh, predictive;
  for (const char* ramp : {"1.0e6", "2.0e6"})
    for (const char* precession : {"0", "0.01", "0.03"}) {
      const std::string yaml = std::string("experiment: bd\nseed: 5\ntrials: 1\nperiods: 20000\nscenario:\n  drift: ") +
                               "{plant: scrambler, rate: 20000, ramp_to: " + ramp + ", precession: " + precession +
                               "}\n  targets: {plant: fixed, state: [1, 0, 0]}\n  polarimeter: {noise_deg: 0.25}\n"
                               "strategies:\n  - {strategy: zoh}\n  - {strategy: predictive}\n";
      const ExperimentConfig cfg = parse_experiment(yaml, "bd.yaml", registry());
      zoh.push_back(breakdown_speed(run_trial(cfg, TrialKey{0, 0, 0})));
      predictive.push_back(breakdown_speed(run_trial(cfg, TrialKey{0, 1, 0})));
    }
  for (std::size_t k = 0; k < zoh.size(); ++k) {
    EXPECT_NEAR(zoh[k], 4.003e5, 0.02 * 4.003e5) << k;
    EXPECT_NEAR(predictive[k], 4.003e5, 0.05 * 4.003e5) << k;
    EXPECT_LT(predictive[k], zoh[k] * 1.01) << k;
  }
}
