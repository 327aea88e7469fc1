// The plants whose properties are the loop's response to their motion — the
// scrambler's breakdown speed, lightning's per-event recovery (docs/design.md §9).
// The Kaplan-Meier summary of their censored values: test_kaplan_meier.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "app/registrations.hpp"
#include "framework/config/registry.hpp"
#include "framework/config/yaml_tree.hpp"
#include "plants/breakdown.hpp"
#include "plants/sop_speed.hpp"
#include "tests/plant_support.hpp"

using namespace poltrack;

namespace {

constexpr double kPi = std::numbers::pi;

TrialContext context(std::uint32_t trial, std::int64_t periods, double period_s = 1e-6) {
  return test::drift_context(43, trial, periods, period_s);
}

using test::make_drift;
using test::property;

// The SOP path: s at t = 0 (before period 1) and after each period.
std::vector<Stokes> path(Drift& d, std::int64_t periods, const Stokes& start) {
  std::vector<Stokes> s{start};
  for (std::int64_t k = 1; k <= periods; ++k) s.push_back(d.advance(k));
  return s;
}

}  // namespace

// Windows of 3: means 0.317 (3), 0.217 (4), 0.083 (5: the lock), 0.15 (6: the break,
// placed at the window's middle, period 5).
TEST(Breakdown, LocksAndBreaksOnTheMovingMean) {
  BreakdownDetector d(0.1, 3);
  const std::vector<double> chords = {0.5, 0.4, 0.05, 0.2, 0.0, 0.25, 0.01, 0.01, 0.01};
  for (std::size_t k = 0; k < chords.size(); ++k) d.observe(static_cast<std::int64_t>(k + 1), chords[k], 0.0);
  EXPECT_EQ(d.locked_at(), 5);
  ASSERT_TRUE(d.broke());
  EXPECT_EQ(d.broke_at(), 5);
  // A lost reading's NaN is the worst chord, 2: it alone breaks a window of 20 at 0.
  BreakdownDetector lost(0.1, 20);
  for (std::int64_t k = 1; k <= 40; ++k) lost.observe(k, k == 30 ? std::nan("") : 0.0, 0.0);
  EXPECT_EQ(lost.locked_at(), 20);
  EXPECT_EQ(lost.broke_at(), 30 - 19 / 2);
  BreakdownDetector never(0.1, 2);
  for (std::int64_t k = 1; k <= 10; ++k) never.observe(k, 0.5, 0.0);
  EXPECT_FALSE(never.locked());
  EXPECT_FALSE(never.broke());
}

// The running sum is recomputed every window: a million periods of a chord just below
// the threshold never creep above it.
TEST(Breakdown, NoRoundingDriftOverLongTrials) {
  BreakdownDetector d(0.1, 7);
  for (std::int64_t k = 1; k <= 1'000'000; ++k) d.observe(k, k % 2 ? 0.1 * (1 - 1e-12) : 0.1 * (1 - 3e-12), 1.0);
  EXPECT_TRUE(d.locked());
  EXPECT_FALSE(d.broke());
}

// Without precession the SOP runs on one great circle, so its path length is the
// angle phi(D) = (r0 + r1) D / 2 exactly: the rotors' recurrence and their resyncs
// (every 4096 periods) keep the closed form's phase, and the state its norm.
TEST(Scrambler, PathLengthIsTheRampsIntegralAndTheStateStaysUnit) {
  const std::int64_t periods = 1'000'000;
  auto d = make_drift("scrambler", "{rate: 1000, ramp_to: 30000, precession: 0}", context(1, periods));
  Stokes prev(0, 0, 1);
  double length = 0.0, worst_norm = 0.0;
  for (std::int64_t k = 1; k <= periods; ++k) {
    const Stokes s = d->advance(k);
    length += SopSpeed::angle_between(prev, s);
    worst_norm = std::max(worst_norm, std::abs(s.norm() - 1.0));
    prev = s;
  }
  EXPECT_NEAR(length, (1000.0 + 30000.0) / 2.0 * 1.0, 1e-6 * length);
  EXPECT_LT(worst_norm, 1e-12);
  EXPECT_NEAR(property(*d, "mean_speed"), 15500.0, 0.02);
  EXPECT_NEAR(property(*d, "max_speed"), 30000.0, 1.0);
}

// With precession eps the SOP's speed is r times a factor within 1 +- (1 + sqrt 2) eps,
// and the great circles turn: over many radians the SOP visits the whole sphere.
TEST(Scrambler, PrecessionBoundsTheSpeedAndCoversTheSphere) {
  const double eps = 0.05, rate = 1e5;
  const std::int64_t periods = 200'000;
  auto d = make_drift("scrambler", "{rate: 1e5, precession: 0.05}", context(2, periods));
  const std::vector<Stokes> s = path(*d, periods, Stokes(0, 0, 1));
  const double bound = (1.0 + std::numbers::sqrt2) * eps;
  std::vector<int> octants(8, 0);
  for (std::size_t k = 1; k < s.size(); ++k) {
    const double v = SopSpeed::angle_between(s[k - 1], s[k]) / 1e-6;
    ASSERT_GT(v, rate * (1.0 - bound) * (1 - 1e-9));
    ASSERT_LT(v, rate * (1.0 + bound) * (1 + 1e-9));
    ++octants[(s[k].x() > 0) + 2 * (s[k].y() > 0) + 4 * (s[k].z() > 0)];
  }
  for (int o = 0; o < 8; ++o) EXPECT_GT(octants[o], static_cast<int>(periods) / 16) << "octant " << o;
}

// A loop whose chord error is 0.1 r / r* (the zoh bound at T = 1 us has a time-averaged
// chord ~ r T / 4) breaks down at r*: the moving mean over a steady ramp is the error at
// its window's middle, and the breakdown speed the SOP's mean speed over that window,
// r there on one great circle (no precession). One that keeps up to the ramp's end
// reports its last window's speed, censored; one that never locks its first window's.
// The lock is the first full window.
TEST(Scrambler, BreakdownSpeedIsTheSpeedWhereTheErrorsMeanReachesTheThreshold) {
  const std::int64_t periods = 100'000;
  const std::string ramped = "{rate: 1000, ramp_to: 200000, precession: 0}";
  auto ramp = [](double k) { return 1e3 + (2e5 - 1e3) * k / 1e5; };
  const double step = ramp(1) - ramp(0);
  for (const double r_star : {2e4, 1.2e5}) {
    auto d = make_drift("scrambler", ramped, context(3, periods));
    for (std::int64_t k = 1; k <= periods; ++k) {
      d->advance(k);
      d->observe(k, 0.1 * ramp(static_cast<double>(k)) / r_star);
    }
    EXPECT_NEAR(property(*d, "breakdown_speed"), r_star, step);
    EXPECT_NEAR(property(*d, "breakdown_rate"), r_star, 2 * step);  // its middle period rounds down
    EXPECT_EQ(property(*d, "breakdown_censored"), 0.0);
    EXPECT_EQ(property(*d, "lock_period"), 100.0);
  }
  auto kept = make_drift("scrambler", ramped, context(3, periods));
  for (std::int64_t k = 1; k <= periods; ++k) {
    kept->advance(k);
    kept->observe(k, 0.01);
  }
  // The mean of r over the last window, periods 99901 .. 100000: r at 99950.
  EXPECT_NEAR(property(*kept, "breakdown_speed"), ramp(99950), 1e-6 * 2e5);
  EXPECT_TRUE(std::isnan(property(*kept, "breakdown_rate")));
  EXPECT_EQ(property(*kept, "breakdown_censored"), 1.0);
  auto lost = make_drift("scrambler", ramped, context(3, 100));
  for (std::int64_t k = 1; k <= 100; ++k) {
    lost->advance(k);
    lost->observe(k, 1.0);
  }
  // A 100-period ramp's first (and only) window: r at its middle, 1000 + 199000 / 2.
  EXPECT_NEAR(property(*lost, "breakdown_speed"), 100500.0, 1e-6 * 2e5);
  EXPECT_EQ(property(*lost, "breakdown_censored"), 0.0);
  EXPECT_TRUE(std::isnan(property(*lost, "lock_period")));
}

TEST(Lightning, AnEventTurnsByItsEnvelopesIntegral) {
  const double peak = 1e5, d = 2e-5, T = 1e-7;
  const double gaussian = peak * d * std::sqrt(2.0 * kPi) * std::erf(2.0 * std::numbers::sqrt2);
  const double damped = peak * d * (1.0 - std::exp(-10.0));
  for (std::uint32_t trial = 0; trial < 4; ++trial)
    for (const auto& [envelope, theta] : {std::pair{"gaussian", gaussian}, std::pair{"damped", damped}}) {
      const std::int64_t periods = 3000;  // the event: from 1e-5 s, 1.6e-4 s or 2e-4 s long
      auto drift = make_drift("lightning",
                              fmt::format("{{linewidth: 0, envelope: {}, peak: 1e5, duration: 2e-5, frequency: 0, "
                                          "first: 1e-5, interval: 1}}",
                                          envelope),
                              context(trial, periods, T));
      const std::vector<Stokes> s = path(*drift, periods, Stokes(0, 0, 1));
      double length = 0.0;
      for (std::size_t k = 1; k < s.size(); ++k) length += SopSpeed::angle_between(s[k - 1], s[k]);
      if (length < 1e-3) continue;  // an axis nearly through the SOP: nothing to measure
      EXPECT_NEAR((s.back() - s.front()).norm() / length, 2.0 * std::sin(theta / 2.0) / theta, 1e-5)
          << envelope << " trial " << trial;
      EXPECT_EQ(property(*drift, "events"), 1.0);
    }
}

// Per event, from a made-up chord error: events every 100 periods from period 51;
// in each window the chord rises above 0.1 at +10, peaks at +15, is back below at
// +30, with one noise spike above 0.1 at +60 after the recovery; the last window is
// cut while disturbed.
TEST(Lightning, PerEventResponseIsPeakPeriodsAboveAndRecovery) {
  const std::int64_t periods = 420;
  auto d = make_drift("lightning", "{linewidth: 0, first: 5e-5, interval: 1e-4}", context(5, periods));
  for (std::int64_t k = 1; k <= periods; ++k) {
    d->advance(k);
    const std::int64_t u = (k - 51) % 100;  // periods since the arrival
    double chord = 0.01;
    if (k >= 51 && u >= 10 && u < 30) chord = 0.5 - 0.02 * static_cast<double>(std::abs(u - 15));
    if (k >= 51 && u == 60) chord = 0.2;
    d->observe(k, chord);
  }
  // Arrivals at 51, 151, 251, 351; the last window (351..420) is cut at +69, after recovering.
  EXPECT_EQ(property(*d, "events"), 4.0);
  EXPECT_DOUBLE_EQ(property(*d, "event_peak_chord"), 0.5);
  EXPECT_DOUBLE_EQ(property(*d, "event_periods_above"), 21.0);  // 20 in the bump, 1 spike
  EXPECT_EQ(property(*d, "event_recovery"), 20.0);              // +10 to +30
  EXPECT_EQ(property(*d, "event_recovery_censored"), 0.0);
  auto cut = make_drift("lightning", "{linewidth: 0, first: 5e-5, interval: 1e-4}", context(5, 170));
  for (std::int64_t k = 1; k <= 170; ++k) {
    cut->advance(k);
    cut->observe(k, k >= 161 ? 0.3 : 0.01);  // the second event (151..170) never recovers
  }
  EXPECT_EQ(property(*cut, "events"), 2.0);
  EXPECT_EQ(property(*cut, "event_recovery"), 10.0);  // 161..170, a lower bound
  EXPECT_EQ(property(*cut, "event_recovery_censored"), 1.0);
  EXPECT_EQ(property(*cut, "event_unrecovered"), 1.0);
}

TEST(Lightning, PoissonArrivalsHaveTheAskedMeanRate) {
  double events = 0.0;
  const int trials = 400;
  for (std::uint32_t t = 0; t < static_cast<std::uint32_t>(trials); ++t) {
    auto d = make_drift("lightning", "{arrivals: poisson, interval: 1e-4}", context(t, 2000));
    path(*d, 2000, Stokes(0, 0, 1));
    events += property(*d, "events");
  }
  // 20 expected per trial (2 ms / 0.1 ms); the mean of 400 Poisson(20) has sd 0.22.
  EXPECT_NEAR(events / trials, 20.0, 1.0);
}

TEST(Lightning, OverlappingWindowsAreBoundedAtConfiguration) {
  EXPECT_THROW(make_drift("lightning", "{duration: 1e-3, interval: 1e-6}", context(0, 10)), InputError);
}

TEST(Scrambler, BreakdownChordAndPeriodsSetWhatCountsAsLost) {
  // chord 0.15 for 50 periods from period 101, then 0.01: the moving mean over W reaches
  // 0.15 * 50 / W + 0.01 (W - 50) / W, at or above 0.1 for W <= 77; 0.15 is lost only
  // for a threshold at or below it.
  auto run = [](const std::string& opts) {
    auto d = make_drift("scrambler", opts, context(6, 400));
    for (std::int64_t k = 1; k <= 400; ++k) {
      d->advance(k);
      d->observe(k, k > 100 && k <= 150 ? 0.15 : 0.01);
    }
    return property(*d, "breakdown_censored") == 0.0;
  };
  EXPECT_TRUE(run("{rate: 1000, ramp_to: 2000, breakdown_periods: 50}"));
  EXPECT_TRUE(run("{rate: 1000, ramp_to: 2000, breakdown_periods: 77}"));
  EXPECT_FALSE(run("{rate: 1000, ramp_to: 2000, breakdown_periods: 78}"));
  EXPECT_FALSE(run("{rate: 1000, ramp_to: 2000, breakdown_periods: 50, breakdown_chord: 0.16}"));
  EXPECT_FALSE(run("{rate: 1000, ramp_to: 2000}"));  // the default window is 100 periods
}

// The damped envelope's rate peak exp(-u/d) cos(2 pi f u): the SOP's speed (|rate|
// times the constant sine of the axis angle) vanishes a quarter oscillation after the
// arrival and is back to exp(-1/(2 f d)) of its start half an oscillation after.
TEST(Lightning, FrequencyAndDurationShapeTheDampedRate) {
  const double T = 1e-7;
  for (std::uint32_t trial = 0; trial < 3; ++trial) {
    auto d = make_drift("lightning",
                        "{linewidth: 0, envelope: damped, peak: 1e5, duration: 2e-5, frequency: 5e4, first: 1e-5, "
                        "interval: 1}",
                        context(trial, 600, T));
    const std::vector<Stokes> s = path(*d, 600, Stokes(0, 0, 1));
    auto speed = [&](double u) {  // over the period that starts u after the arrival (1e-5 s)
      const auto k = static_cast<std::size_t>(std::llround((1e-5 + u) / T));
      return SopSpeed::angle_between(s[k], s[k + 1]);
    };
    const double start = speed(0.0);
    if (start < 1e-6) continue;  // an axis nearly through the SOP
    EXPECT_LT(speed(5e-6 - T / 2), 0.02 * start) << trial;
    EXPECT_NEAR(speed(1e-5) / start, std::exp(-0.5), 0.02) << trial;
  }
}

// Without events the drift is the quiescent random walk: the rotation's mean square
// 12 s^2 times E[sin^2] = 2/3 of the angle between its isotropic axis and the SOP —
// an rms SOP speed of sqrt(8 s^2) / T.
TEST(Lightning, LinewidthSetsTheQuiescentWalk) {
  double squares = 0.0;
  const int trials = 20;
  for (std::uint32_t t = 0; t < static_cast<std::uint32_t>(trials); ++t) {
    auto d = make_drift("lightning", "{linewidth: 100, first: 1}", context(t, 5000));
    path(*d, 5000, Stokes(0, 0, 1));
    EXPECT_EQ(property(*d, "events"), 0.0);
    squares += std::pow(property(*d, "rms_speed"), 2);
  }
  const double s2 = 2.0 * kPi * 100.0 * 1e-6;
  EXPECT_NEAR(std::sqrt(squares / trials), std::sqrt(8.0 * s2) / 1e-6, 0.01 * std::sqrt(8.0 * s2) / 1e-6);
}

TEST(Lightning, RecoveryChordSetsWhatCountsAsDisturbed) {
  auto above = [](const std::string& opts) {
    auto d = make_drift("lightning", opts, context(7, 300));
    for (std::int64_t k = 1; k <= 300; ++k) {
      d->advance(k);
      d->observe(k, k > 60 && k <= 70 ? 0.15 : 0.01);
    }
    return property(*d, "event_periods_above");
  };
  EXPECT_EQ(above("{linewidth: 0, first: 5e-5, interval: 1}"), 10.0);
  EXPECT_EQ(above("{linewidth: 0, first: 5e-5, interval: 1, recovery_chord: 0.2}"), 0.0);
}
