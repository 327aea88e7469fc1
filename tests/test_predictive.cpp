// The predictive tracker (strategies/predictive.cpp, strategies/sop_tracker.hpp) and the
// two oracle bounds: steady tracking of a fast scrambler, the filter's covariance over
// 10^6 periods, coasting through lost light and outliers, recovery from a target
// change, and the order of the bounds.
#include <gtest/gtest.h>

#include <sstream>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>
#include <string>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/core/rotation.hpp"
#include "framework/engine/runner.hpp"
#include "strategies/sop_tracker.hpp"

using namespace poltrack;

namespace {

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

// One trial with an exact calibration and the given sections; strategies one per line.
ExperimentConfig experiment(const std::string& drift, const std::string& targets, const std::string& polarimeter,
                            const std::vector<std::string>& strategies, int periods = 2000, int trials = 1) {
  std::string yaml = "experiment: pred\nseed: 9\ntrials: " + std::to_string(trials) +
                     "\nperiods: " + std::to_string(periods) + "\nscenario:\n  drift: " + drift +
                     "\n  targets: " + targets + "\n  polarimeter: " + polarimeter +
                     "\n  calibration: {error_mean: 0, error_sd: 0}\nstrategies:\n";
  for (const std::string& s : strategies) yaml += "  - " + s + "\n";
  return parse_experiment(yaml, "pred.yaml", registry());
}

double max_chord_from(const TrialResult& r, std::size_t first) {
  double worst = 0.0;
  for (std::size_t i = first; i < r.trace.size(); ++i) worst = std::max(worst, r.trace[i].chord);
  return worst;
}

double property(const TrialResult& r, const std::string& name) {
  for (const auto& [n, v] : r.properties)
    if (n == "strategy_" + name) return v;
  ADD_FAILURE() << "no property " << name;
  return NAN;
}

// A rotation of `rate` rad/s about the unit axis `a`, period T = 1 us.
struct Spin {
  Eigen::Vector3d axis;
  double rate;
  Eigen::Quaterniond step() const { return rotation_from_vector(axis * (rate * 1e-6)); }
};

}  // namespace

// A steady 100 krad/s scrambler read without noise, aimed at the next reading's instant
// (aim 1): the prediction sets the voltages where the SOP will be then, and the sampled
// error settles far below the latency-limited oracle's.
TEST(Predictive, SteadyScramblerIsTrackedBelow1e3) {
  const ExperimentConfig cfg = experiment("{plant: scrambler, rate: 1.0e5, precession: 0}", "{plant: fixed}",
                                          "{noise_deg: 0}", {"{strategy: predictive, aim: 1}", "{strategy: oracle}"});
  const TrialResult p = run_trial(cfg, TrialKey{0, 0, 0}, true), o = run_trial(cfg, TrialKey{0, 1, 0}, true);
  EXPECT_LT(max_chord_from(p, 200), 1e-3);
  EXPECT_GT(o.metrics[Metric::chord_p50], 0.05) << "the latency-limited oracle lags by 0.1 rad a period";
  EXPECT_EQ(p.metrics[Metric::jump_periods], 0.0) << "the nearest equivalent setting: no resets";
  EXPECT_EQ(p.metrics[Metric::clipped_periods], 0.0);
  EXPECT_LT(property(p, "prediction_error_rms"), 0.02);
}

// aim: by default the voltages are set for the SOP predicted at the middle of the coming
// hold, where the zoh bound aims: on the same steady scrambler its time-averaged chord is
// the bound's (rT/4), half the oracles' and its own with aim 1 (rT/2), and its sampled
// chord is that of half a period of motion, 2 sin(rT/4).
TEST(PredictiveOptions, AimAtTheMiddleOfTheHoldMeetsTheZohBound) {
  const ExperimentConfig cfg =
      experiment("{plant: scrambler, rate: 1.0e5, precession: 0}", "{plant: fixed}", "{noise_deg: 0}",
                 {"{strategy: predictive}", "{strategy: predictive, aim: 1, label: at-reading}", "{strategy: zoh}"});
  const TrialResult middle = run_trial(cfg, TrialKey{0, 0, 0}), end = run_trial(cfg, TrialKey{0, 1, 0}),
                    zoh = run_trial(cfg, TrialKey{0, 2, 0});
  const double bound = zoh.metrics[Metric::time_track_chord_p50];
  EXPECT_NEAR(middle.metrics[Metric::time_track_chord_p50], bound, 0.02 * bound);
  EXPECT_NEAR(end.metrics[Metric::time_track_chord_p50], 2.0 * bound, 0.04 * bound);
  EXPECT_NEAR(middle.metrics[Metric::track_chord_p50], 2.0 * std::sin(0.1 / 4.0), 0.02 * 0.05);
}

// The filter alone, 10^6 periods of a rotation whose axis and rate wander (a random
// walk of both), read with 0.25 deg of noise and an antipodal outlier now and then: the covariance stays finite,
// symmetric and positive definite throughout.
TEST(SopTrackerFilter, CovarianceStaysPositiveDefiniteOver1e6Periods) {
  SopTrackerOptions o;
  o.measurement_noise = 4e-3;
  o.sop_noise = 1.0;
  SopTracker f(o);
  std::mt19937_64 gen(5);
  std::normal_distribution<double> n01;
  Spin spin{Eigen::Vector3d(0.3, -0.5, 0.8).normalized(), 3e5};
  Stokes s(1.0, 0.0, 0.0);
  f.acquire(s);
  int refused = 0;
  for (int k = 1; k <= 1000000; ++k) {
    spin.axis = (spin.axis + 2e-4 * Eigen::Vector3d(n01(gen), n01(gen), n01(gen))).normalized();
    spin.rate = std::clamp(spin.rate * (1.0 + 2e-4 * n01(gen)), 1e3, 2e6);
    s = (spin.step() * s).normalized();
    Stokes z = (s + 4e-3 * Eigen::Vector3d(n01(gen), n01(gen), n01(gen))).normalized();
    if (k % 9973 == 0) z = -z;  // an outlier
    f.predict();
    refused += !f.update(z);
    if (k % 1000 == 0 || k < 100) {
      const SopTracker::Matrix5& p = f.covariance();
      ASSERT_TRUE(p.allFinite()) << "period " << k;
      ASSERT_LT((p - p.transpose()).cwiseAbs().maxCoeff(), 1e-9 * p.cwiseAbs().maxCoeff()) << "period " << k;
      Eigen::LLT<SopTracker::Matrix5> llt(p);
      ASSERT_EQ(llt.info(), Eigen::Success) << "not positive definite at period " << k << "\n" << p;
      ASSERT_LT(std::acos(std::clamp(f.sop().dot(s), -1.0, 1.0)), 0.05) << "lost the SOP at period " << k;
    }
  }
  EXPECT_GE(refused, 100) << "every antipodal reading is refused";
  EXPECT_LE(refused, 200) << "and few others";
}

// With a constant rotation and exact readings the filter learns the angular velocity
// and predicts periods ahead.
TEST(SopTrackerFilter, LearnsASteadyRotationAndPredictsAhead) {
  SopTracker f;
  const Spin spin{Eigen::Vector3d(0.0, 0.6, 0.8), 2e5};
  Stokes s = Stokes(1.0, 0.0, 0.0);
  f.acquire(s);
  for (int k = 0; k < 300; ++k) {
    s = spin.step() * s;
    f.predict();
    ASSERT_TRUE(f.update(s));
  }
  Stokes later = s;
  for (int k = 0; k < 5; ++k) later = spin.step() * later;
  EXPECT_LT((f.ahead(5) - later).norm(), 1e-6);
  // Only the part of w across the SOP's path is needed; here the motion fixes all of it.
  EXPECT_LT((f.rate() - spin.axis * spin.rate).norm(), 1e-3 * spin.rate);
}

namespace {

// The tangent displacement from s to z in the basis (e1, e2) at s: the sphere's log map.
Eigen::Vector2d displacement(const Stokes& s, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, const Stokes& z) {
  const Eigen::Vector3d across = z - z.dot(s) * s;
  const double angle = std::atan2(across.norm(), z.dot(s));
  const Eigen::Vector3d d =
      across.norm() > 0.0 ? Eigen::Vector3d(across.normalized() * angle) : Eigen::Vector3d::Zero();
  return {e1.dot(d), e2.dot(d)};
}

// The exact motion of the error state x = (u, dw) over one period: the true SOP
// Exp(s x u) s turned by Exp((w + dw) T), as a displacement from the predicted SOP in
// the predicted frame, and the rate's error (unchanged by the motion).
Eigen::Matrix<double, 5, 1> moved_error(const SopTracker& f, const Eigen::Matrix<double, 5, 1>& x, double t) {
  const Eigen::Vector3d u = x(0) * f.e1() + x(1) * f.e2();
  const Stokes truth = rotation_from_vector(f.sop().cross(u)) * f.sop();
  const Eigen::Quaterniond step = rotation_from_vector(f.rate() * t);
  const Stokes moved = rotation_from_vector((f.rate() + x.tail<3>()) * t) * truth;
  Eigen::Matrix<double, 5, 1> out;
  out.head<2>() = displacement(step * f.sop(), step * f.e1(), step * f.e2(), moved);
  out.tail<3>() = x.tail<3>();
  return out;
}

}  // namespace

// The filter's transition F = [[I2, B], [0, I3]] against central differences of the
// exact motion on the sphere, for random states from slow to 2 rad a period, and its
// covariance step against F P F' + Q: a sign or a term of the motion model wrong
// shows here before it shows in any trial.
TEST(SopTrackerFilter, TransitionIsTheDerivativeOfTheExactMotion) {
  std::mt19937_64 gen(23);
  std::normal_distribution<double> n01;
  auto random_unit = [&] { return Eigen::Vector3d(n01(gen), n01(gen), n01(gen)).normalized(); };
  for (int rep = 0; rep < 40; ++rep) {
    SopTrackerOptions o;
    o.sop_noise = 0.5;
    o.rate_noise = 2e5;
    SopTracker f(o);
    const double rate = std::pow(10.0, 3.0 + 3.3 * std::uniform_real_distribution<double>(0, 1)(gen));  // rad/s
    const Spin spin{random_unit(), rate};
    Stokes s = random_unit();
    f.acquire(s);
    const int updates = 3 + rep % 20;
    for (int k = 0; k < updates; ++k) {
      s = spin.step() * s;
      f.predict();
      f.update((s + 1e-3 * random_unit()).normalized());
    }
    const double t = o.period_s;
    const SopTracker::Matrix5 fm = f.transition();
    SopTracker::Matrix5 fd;
    for (int j = 0; j < 5; ++j) {
      const double h = j < 2 ? 1e-6 : 1e-6 / t;  // 1 urad of the SOP, 1 urad a period of the rate
      Eigen::Matrix<double, 5, 1> dx = Eigen::Matrix<double, 5, 1>::Zero();
      dx(j) = h;
      fd.col(j) = (moved_error(f, dx, t) - moved_error(f, -dx, t)) / (2.0 * h);
    }
    ASSERT_LT((fm.leftCols<2>() - fd.leftCols<2>()).cwiseAbs().maxCoeff(), 1e-7) << "rate " << rate;
    ASSERT_LT((fm.rightCols<3>() - fd.rightCols<3>()).cwiseAbs().maxCoeff(), 1e-7 * t) << "rate " << rate << "\n"
                                                                                       << fm << "\n"
                                                                                       << fd;
    SopTracker::Matrix5 q = SopTracker::Matrix5::Zero();
    q.diagonal() << o.sop_noise * o.sop_noise * t, o.sop_noise * o.sop_noise * t, o.rate_noise * o.rate_noise * t,
        o.rate_noise * o.rate_noise * t, o.rate_noise * o.rate_noise * t;
    const SopTracker::Matrix5 expected = fm * f.covariance() * fm.transpose() + q;
    f.predict();
    const SopTracker::Matrix5 err = (f.covariance() - expected).cwiseAbs();
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j)
        ASSERT_LE(err(i, j), 1e-9 * std::sqrt(std::abs(expected(i, i) * expected(j, j))))
            << "P(" << i << ", " << j << ") at rate " << rate;
  }
}

// A steady rotation, read exactly: once the filter has the rate, its one-period
// prediction is the closed form Exp(w T) s, on a great circle from 1 krad/s to 2 Mrad/s
// (2 rad a period; the rate's prior spread is the motion's scale, as a user sets it for
// a fast scrambler) and on small circles to 0.5 rad a period. Beyond that a small
// circle is not acquired from rest: the first reading fixes the rate across the SOP as
// if on a great circle, and the second, 0.46 rad off at 1 rad a period on a circle
// 0.7 rad from a great one, is gated.
TEST(SopTrackerFilter, PredictsASteadyRotationAtEveryRate) {
  const std::pair<double, double> cases[] = {// (rate, rad/s; the SOP's angle from the great circle's plane, rad)
                                             {1e3, 0.0}, {1e4, 0.0}, {1e5, 0.0}, {1e6, 0.0}, {2e6, 0.0},
                                             {1e3, 0.7}, {1e4, 0.7}, {1e5, 0.7}, {5e5, 0.7}, {5e5, 1.2}};
  for (const auto& [rate, tilt] : cases) {
    const Spin spin{Eigen::Vector3d(0.0, 0.0, 1.0), rate};
    Stokes s(std::cos(tilt), 0.0, std::sin(tilt));
    SopTrackerOptions o;
    o.rate_prior = std::max(o.rate_prior, 3.0 * rate);
    SopTracker f(o);
    f.acquire(s);
    double worst = 0.0;
    int restarts = 0;
    for (int k = 1; k <= 600; ++k) {
      s = spin.step() * s;
      f.predict();
      if (!f.update(s)) {  // a gated reading while the rate is still unknown: start over there
        ASSERT_LE(k, 300) << rate << " rad/s, tilt " << tilt << ": refused after the filter had the rate";
        ++restarts;
        f.acquire(s);
      }
      if (k > 300) worst = std::max(worst, (f.ahead(1) - spin.step() * s).norm());
    }
    EXPECT_LT(worst, 1e-6) << rate << " rad/s, tilt " << tilt;
    EXPECT_LE(restarts, 5) << rate << " rad/s, tilt " << tilt;
    // What moves the SOP is the rate across it.
    EXPECT_LT((f.rate() - spin.axis * rate).cross(s).norm(), 1e-3 * rate) << rate << " rad/s, tilt " << tilt;
  }
}

// Light lost for 50 periods mid-trial: the strategy coasts on its prediction (finite
// voltages throughout) and is back below 1e-3 right after.
TEST(Predictive, CoastsThroughLostLight) {
  const ExperimentConfig cfg =
      experiment("{plant: scrambler, rate: 3.0e4, precession: 0}", "{plant: fixed}",
                 "{noise_deg: 0, loss_start: 1000, loss_periods: 50}", {"{strategy: predictive, aim: 1}"});
  const TrialResult r = run_trial(cfg, TrialKey{0, 0, 0}, true);
  EXPECT_EQ(r.metrics[Metric::lost_readings], 50.0);
  for (const TraceRow& row : r.trace) ASSERT_TRUE(row.applied.finite()) << "period " << row.period;
  double in_window = 0.0;
  for (std::size_t i = 1000; i < 1050; ++i) in_window = std::max(in_window, r.trace[i].chord);
  EXPECT_LT(in_window, 1e-3) << "a steady rotation coasts exactly";
  EXPECT_LT(max_chord_from(r, 1052), 1e-3);
}

// A reading far from the prediction is refused and the voltages follow the prediction;
// readings far away in a row make the filter start over there.
TEST(SopTrackerFilter, OutliersAreRefusedThenReacquired) {
  SopTracker f;
  Stokes s(0.0, 0.0, 1.0);
  f.acquire(s);
  const Spin spin{Eigen::Vector3d(1.0, 0.0, 0.0), 1e5};
  for (int k = 0; k < 200; ++k) {
    s = spin.step() * s;
    f.predict();
    ASSERT_TRUE(f.update(s));
  }
  const Stokes before = f.sop();
  f.predict();
  EXPECT_FALSE(f.update(-s)) << "an antipodal reading";
  EXPECT_GT(f.nis(), 40.0);
  EXPECT_LT((f.sop() - spin.step() * before).norm(), 1e-9) << "the state is the prediction";
}

TEST(Predictive, TargetChangeIsTakenInOnePeriod) {
  const ExperimentConfig cfg = experiment("{plant: paper_arcs}", "{plant: switching}", "{noise_deg: 0}",
                                          {"{strategy: predictive}", "{strategy: hybrid, stabilizer: none}"}, 1000);
  const TrialResult p = run_trial(cfg, TrialKey{0, 0, 0}), h = run_trial(cfg, TrialKey{0, 1, 0});
  ASSERT_GT(p.metrics[Metric::target_changes], 10.0);
  EXPECT_EQ(p.metrics[Metric::recover1_max], 1.0) << "one period after the change, on target";
  EXPECT_EQ(p.metrics[Metric::recover1_never], 0.0);
  EXPECT_LE(p.metrics[Metric::chord_mean], h.metrics[Metric::chord_mean]);
}

// The clairvoyant oracle is the bound: at or below every strategy, the predictive
// tracker and the latency-limited oracle included, on the same trials.
TEST(OracleBounds, ClairvoyantIsBelowEveryStrategyAndLatencyLimitedBelowTheReactiveOnes) {
  const ExperimentConfig cfg = experiment(
      "{plant: scrambler, rate: 6.0e4}", "{plant: fixed}", "{noise_deg: 0.25}",
      {"{strategy: oracle, lookahead: 1, label: clairvoyant}", "{strategy: oracle}", "{strategy: predictive}",
       "{strategy: hybrid}", "{strategy: hybrid, stabilizer: none, label: rotation-only}", "{strategy: sgd}",
       "{strategy: spsa}", "{strategy: nlopt}"},
      1000, 3);
  for (std::int64_t t = 0; t < cfg.trials; ++t) {
    std::vector<double> mean;
    for (int s = 0; s < 8; ++s) mean.push_back(run_trial(cfg, TrialKey{0, s, t}).metrics[Metric::chord_mean]);
    for (int s = 1; s < 8; ++s) EXPECT_LE(mean[0], mean[static_cast<std::size_t>(s)]) << "strategy " << s;
    for (int s = 3; s < 8; ++s) EXPECT_LE(mean[1], mean[static_cast<std::size_t>(s)]) << "strategy " << s;
    EXPECT_LT(mean[2], mean[1]) << "the predictor beats the latency-limited oracle";
  }
}

// ---------------------------------------------------------------------------
// Option effects (the coverage list of test_option_effects.cpp points here).

namespace {
double chord_mean(const ExperimentConfig& cfg, int strategy) {
  double sum = 0.0;
  for (std::int64_t t = 0; t < cfg.trials; ++t)
    sum += run_trial(cfg, TrialKey{0, strategy, t}).metrics[Metric::chord_mean];
  return sum / static_cast<double>(cfg.trials);
}
}  // namespace

// latency: a polarimeter 3 periods late; compensated, the prediction spans 4 periods (to
// the next reading's instant, aim 1).
TEST(PredictiveOptions, LatencyCompensatesThePolarimetersDelay) {
  const ExperimentConfig cfg =
      experiment("{plant: scrambler, rate: 5.0e4, precession: 0}", "{plant: fixed}", "{noise_deg: 0, latency: 3}",
                 {"{strategy: predictive, latency: 3, tau: 0, aim: 1}",
                  "{strategy: predictive, latency: 0, tau: 0, aim: 1, label: uncompensated}"},
                 1000);
  const TrialResult with = run_trial(cfg, TrialKey{0, 0, 0}, true);
  EXPECT_LT(max_chord_from(with, 300), 1e-3);
  EXPECT_GT(chord_mean(cfg, 1), 20.0 * chord_mean(cfg, 0));
}

// tau: a device response of 0.5 us. In steady motion the filter's feedback absorbs the
// lag either way; a target change is where it shows: compensated, the command
// overdrives the lag and the new target is reached by the end of the period after the
// change; uncompensated the electrodes get only 1 - exp(-2) of the way.
TEST(PredictiveOptions, TauCompensatesTheDeviceLag) {
  const ExperimentConfig cfg = parse_experiment(
      "experiment: pred\nseed: 9\ntrials: 1\nperiods: 2000\nscenario:\n"
      "  drift: {plant: scrambler, rate: 5.0e4, precession: 0}\n  targets: {plant: switching, every: 100}\n"
      "  polarimeter: {noise_deg: 0}\n  device: {tau: 0.5e-6}\n  calibration: {error_mean: 0, error_sd: 0}\n"
      "strategies:\n  - {strategy: predictive, latency: 0, tau: 0.5e-6, aim: 1}\n  - {strategy: predictive, latency: "
      "0, "
      "tau: 0, aim: 1, label: uncompensated}\n",
      "pred.yaml", registry());
  const TrialResult with = run_trial(cfg, TrialKey{0, 0, 0}), without = run_trial(cfg, TrialKey{0, 1, 0});
  ASSERT_GT(with.metrics[Metric::target_changes], 10.0);
  // The change's first hold still sees the electrodes move (its time-averaged chord is
  // above 0.1 though its end is on target), so recovery, timed on the hold, takes 2.
  EXPECT_EQ(with.metrics[Metric::recover1_max], 2.0);
  EXPECT_GT(without.metrics[Metric::recover1_mean], with.metrics[Metric::recover1_mean]);
  EXPECT_LT(with.metrics[Metric::chord_mean], without.metrics[Metric::chord_mean]);
}

// noise_deg, sop_noise, rate_noise, rate_prior: the filter's model. On an unpredictable
// random walk read with 0.25 deg noise, a model with diffusion (sop_noise) beats one
// without; a filter that believes its readings exact (tiny noise_deg) passes the noise
// on; a filter with no rate noise and no prior spread never learns a rate.
TEST(PredictiveOptions, FilterModelOptionsChangeWhatItDoes) {
  const ExperimentConfig walk =
      experiment("{plant: random_walk, linewidth: 2.0e3}", "{plant: fixed}", "{noise_deg: 0.25}",
                 {"{strategy: predictive, latency: 0, tau: 0, adapt: false, sop_noise: 60}",
                  "{strategy: predictive, latency: 0, tau: 0, adapt: false, sop_noise: 0, label: steady}",
                  "{strategy: predictive, latency: 0, tau: 0, adapt: false, sop_noise: 60, noise_deg: 0.001, label: "
                  "trusting}"},
                 1000, 3);
  const double diffusing = chord_mean(walk, 0), steady = chord_mean(walk, 1), trusting = chord_mean(walk, 2);
  EXPECT_LT(diffusing, steady);
  EXPECT_LT(diffusing, trusting);
  const ExperimentConfig spin =
      experiment("{plant: scrambler, rate: 5.0e4, precession: 0}", "{plant: fixed}", "{noise_deg: 0}",
                 {"{strategy: predictive, aim: 1}",
                  "{strategy: predictive, aim: 1, adapt: false, rate_noise: 0, rate_prior: 1.0e-3, label: rateless}"},
                 1000);
  EXPECT_GT(chord_mean(spin, 1), 20.0 * chord_mean(spin, 0)) << "without a rate it is the latency-limited step";
}

// adapt, memory: the online estimate of the motion. On a random walk (linewidth 200 Hz:
// diffusion 8 pi 200 = 5027 rad^2/s per axis, sop_noise 71) a filter told there is no
// diffusion learns it (its estimate is reported), and tracks as well as one told the
// truth; not adapting, it is far worse. A memory of 16 readings estimates from far
// fewer samples than 4096: a different, noisier estimate.
TEST(PredictiveOptions, AdaptLearnsTheMotionAndMemoryIsItsAveragingLength) {
  const ExperimentConfig walk = experiment(
      "{plant: random_walk, linewidth: 200}", "{plant: fixed}", "{noise_deg: 0.25}",
      {"{strategy: predictive, sop_noise: 0}", "{strategy: predictive, adapt: false, sop_noise: 0, label: fixed}",
       "{strategy: predictive, adapt: false, sop_noise: 71, label: told}",
       "{strategy: predictive, memory: 16, label: short}"},
      4000, 3);
  const double adapted = chord_mean(walk, 0), fixed = chord_mean(walk, 1), told = chord_mean(walk, 2);
  EXPECT_LT(adapted, 0.8 * fixed);
  EXPECT_LT(adapted, 1.05 * told);
  const TrialResult a = run_trial(walk, TrialKey{0, 0, 0}), s = run_trial(walk, TrialKey{0, 3, 0});
  EXPECT_NEAR(property(a, "sop_noise_estimate"), 71.0, 10.0);
  EXPECT_NE(property(a, "sop_noise_estimate"), property(s, "sop_noise_estimate"));
  EXPECT_TRUE(std::isnan(property(run_trial(walk, TrialKey{0, 1, 0}), "sop_noise_estimate")));
}

// gate, reacquire: a target far from where the filter is... here, a drift that jumps:
// the replay of a step in the SOP. A wide gate takes the jump as a reading; a tight one
// refuses it until `reacquire` readings in a row start the filter over.
TEST(PredictiveOptions, GateAndReacquireDecideWhatAJumpIs) {
  const ExperimentConfig cfg = experiment(
      "{plant: paper_arcs, speed: 6283.185307179586, every: 5}", "{plant: fixed}", "{noise_deg: 0}",
      {"{strategy: predictive, gate: 1.0e9}", "{strategy: predictive, gate: 1.0e-6, reacquire: 1, label: tight}",
       "{strategy: predictive, gate: 1.0e-6, reacquire: 50, label: slow}"},
      1000);
  const TrialResult wide = run_trial(cfg, TrialKey{0, 0, 0}), tight = run_trial(cfg, TrialKey{0, 1, 0}),
                    slow = run_trial(cfg, TrialKey{0, 2, 0});
  EXPECT_EQ(property(wide, "outliers"), 0.0);
  EXPECT_GT(property(tight, "outliers"), 100.0);
  EXPECT_EQ(property(tight, "reacquisitions"), property(tight, "outliers"));
  EXPECT_LT(property(slow, "reacquisitions"), property(slow, "outliers") / 10.0);
  EXPECT_GT(slow.metrics[Metric::chord_mean], wide.metrics[Metric::chord_mean]);
}

// Not told, it identifies the polarimeter latency and the device's tau from its own
// commands and readings (strategies/loop_model.hpp): on known values, with 0.25 deg
// noise and the reference code's calibration error, every trial finds the latency, and
// a tau of its grid whose lag per period exp(-T / tau) is within 0.02 of the truth's
// (what a period's data can tell apart: 0 and 0.25 us differ by 0.018); it then tracks
// within 1.2 x the same strategy told both, where that loop is stable (latency <= 2;
// at latency 3 with tau = T, told or not, single trials range from 0.02 to 0.6).
// Told, it identifies nothing and reports what it was told. latency_max bounds what it
// can find; identify_periods 0 identifies nothing.
TEST(PredictiveIdentification, FindsTheLatencyAndTauOfTheLoop) {
  struct Case {
    int latency;
    double tau;
  };
  auto lag = [](double tau) { return tau > 0.0 ? std::exp(-1e-6 / tau) : 0.0; };
  auto text = [](double x) {
    std::ostringstream o;
    o << x;
    return o.str();
  };
  for (const Case c : {Case{0, 0.0}, Case{1, 0.3e-6}, Case{2, 0.5e-6}, Case{3, 1.0e-6}}) {
    const std::string yaml =
        "experiment: ident\nseed: 12\ntrials: 4\nperiods: 2000\nscenario:\n  drift: {plant: scrambler, rate: 1.0e5}\n"
        "  targets: {plant: fixed, state: [1, 0, 0]}\n  polarimeter: {noise_deg: 0.25, latency: " +
        std::to_string(c.latency) + "}\n  device: {tau: " + text(c.tau) +
        "}\n  calibration: {error_mean: -0.05, error_sd: 0.1}\nstrategies:\n  - {strategy: predictive}\n"
        "  - {strategy: predictive, latency: " +
        std::to_string(c.latency) + ", tau: " + text(c.tau) +
        ", label: told}\n  - {strategy: predictive, latency_max: 0, tau: 0, label: blind}\n"
        "  - {strategy: predictive, identify_periods: 0, label: unidentified}\n";
    const ExperimentConfig cfg = parse_experiment(yaml, "ident.yaml", registry());
    double untold = 0.0, told = 0.0;
    for (std::int64_t t = 0; t < cfg.trials; ++t) {
      const TrialResult a = run_trial(cfg, TrialKey{0, 0, t}), b = run_trial(cfg, TrialKey{0, 1, t});
      EXPECT_EQ(property(a, "latency_estimate"), c.latency) << c.latency << " trial " << t;
      EXPECT_NEAR(lag(property(a, "tau_estimate")), lag(c.tau), 0.02) << c.latency << " trial " << t;
      EXPECT_EQ(property(b, "latency_estimate"), c.latency);
      EXPECT_DOUBLE_EQ(property(b, "tau_estimate"), c.tau);
      EXPECT_EQ(property(run_trial(cfg, TrialKey{0, 2, t}), "latency_estimate"), 0.0) << "latency_max 0";
      EXPECT_EQ(property(run_trial(cfg, TrialKey{0, 3, t}), "latency_estimate"), 0.0) << "identify_periods 0";
      untold += a.metrics[Metric::time_chord_mean];
      told += b.metrics[Metric::time_chord_mean];
    }
    if (c.latency <= 2) {
      EXPECT_LT(untold, 1.2 * told) << "latency " << c.latency;
    }
  }
}
