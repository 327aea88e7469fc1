// The drift plants against the closed forms of their statistics (docs/design.md §9),
// their unit-norm contract over long trials, and the speeds they report.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "app/registrations.hpp"
#include "framework/config/registry.hpp"
#include "framework/config/yaml_tree.hpp"
#include "framework/core/random.hpp"
#include "framework/core/rotation.hpp"
#include "plants/czegledi_step.hpp"
#include "plants/ou_spline.hpp"
#include "plants/rotation_ode.hpp"
#include "plants/sop_speed.hpp"
#include "tests/plant_support.hpp"

using namespace poltrack;

namespace {

constexpr double kPi = std::numbers::pi;

const Registry& registry() { return test::builtin_registry(); }

TrialContext context(std::uint32_t trial, std::int64_t periods, double period_s = 1e-6,
                     Stokes start = Stokes(0, 0, 1)) {
  return test::drift_context(41, trial, periods, period_s, start);
}

using test::make_drift;
using test::property;

// Three normals drawn in sequence (as one call's arguments their order would be the
// compiler's, and the cases another compiler's).
Eigen::Vector3d normal3(RandomStream& g) {
  const double x = g.normal(), y = g.normal(), z = g.normal();
  return {x, y, z};
}

// The random walk's per-period variance s^2 = 2 pi dp T.
double walk_variance(double linewidth, double period_s) { return 2.0 * kPi * linewidth * period_s; }

}  // namespace

// Over 4000 trials of 40 periods from random starts: the lag-k autocorrelation of the
// SOP is rho^k with rho = (1 + 2 (1 - 4 s^2) e^(-2 s^2)) / 3, and the mean squared
// Stokes rotation per period is 12 s^2 — with s^2 = 2 pi dp T, not 2 dp T: a walk
// without the pi would decorrelate pi times slower and fail both by far.
TEST(RandomWalk, StatisticsMatchTheirClosedForms) {
  for (const double linewidth : {200.0, 2000.0, 20000.0}) {
    const double s2 = walk_variance(linewidth, 1e-6);
    const double rho = (1.0 + 2.0 * (1.0 - 4.0 * s2) * std::exp(-2.0 * s2)) / 3.0;
    const int trials = 4000, periods = 40, lags = 8;
    std::vector<double> corr(lags + 1, 0.0);
    std::vector<long long> n(lags + 1, 0);
    double rotation_squares = 0.0;
    RandomStream starts(StreamKey{42, 0, 0, Purpose::drift});
    for (int t = 0; t < trials; ++t) {
      const double z = 2.0 * starts.uniform() - 1.0, phi = 2.0 * kPi * starts.uniform();
      const double r = std::sqrt(1.0 - z * z);
      auto drift = make_drift(
          "random_walk", fmt::format("{{linewidth: {}}}", linewidth),
          context(static_cast<std::uint32_t>(t), periods, 1e-6, Stokes(r * std::cos(phi), r * std::sin(phi), z)));
      std::vector<Stokes> s;
      for (std::int64_t k = 1; k <= periods; ++k) s.push_back(drift->advance(k));
      for (int lag = 1; lag <= lags; ++lag)
        for (int i = 0; i + lag < periods; ++i) {
          corr[static_cast<std::size_t>(lag)] +=
              s[static_cast<std::size_t>(i)].dot(s[static_cast<std::size_t>(i + lag)]);
          ++n[static_cast<std::size_t>(lag)];
        }
      const double rot = property(*drift, "rms_rotation");
      rotation_squares += rot * rot;
    }
    for (int lag = 1; lag <= lags; ++lag) {
      const double got = corr[static_cast<std::size_t>(lag)] / static_cast<double>(n[static_cast<std::size_t>(lag)]);
      const double want = std::pow(rho, lag);
      // A single product s(t+k).s(t) has a standard deviation below (1 - rho^2k)^(1/2);
      // the trials are independent, the lags within a trial are not: 4 standard errors
      // of the trial means.
      const double se = std::sqrt(std::max(1.0 - want * want, 1e-6) / trials);
      EXPECT_NEAR(got, want, 4.0 * se) << "linewidth " << linewidth << " lag " << lag;
      if (lag == lags) {
        const double without_pi = (1.0 + 2.0 * (1.0 - 4.0 * s2 / kPi) * std::exp(-2.0 * s2 / kPi)) / 3.0;
        EXPECT_GT(std::abs(got - std::pow(without_pi, lag)), 4.0 * se)
            << "indistinguishable from the walk without pi, linewidth " << linewidth;
      }
    }
    // (2|a|)^2 = 4 s^2 chi^2_3: mean 12 s^2, relative sd 4 sqrt(6) / 12 per period; 4
    // standard errors of the mean over the trials x periods independent draws.
    const double mean_square = rotation_squares / trials;
    const double relative_se = 4.0 * std::sqrt(6.0) / 12.0 / std::sqrt(trials * periods);
    EXPECT_NEAR(mean_square / (12.0 * s2), 1.0, 4.0 * relative_se);
    // Without the pi, 12 s^2 / pi: far outside.
    EXPECT_GT(std::abs(mean_square / (12.0 * s2 / kPi) - 1.0), 100.0 * relative_se);
  }
}

// For small steps the autocorrelation is about exp(-8 pi dp t): checked at t = 1 ms.
TEST(RandomWalk, SmallStepsDecorrelateAsExpMinus8PiDpT) {
  const double linewidth = 50.0, period_s = 1e-6;
  const int trials = 3000, periods = 1000;
  double sum = 0.0;
  for (int t = 0; t < trials; ++t) {
    const TrialContext ctx = context(static_cast<std::uint32_t>(t), periods, period_s, Stokes(1, 0, 0));
    auto drift = make_drift("random_walk", fmt::format("{{linewidth: {}}}", linewidth), ctx);
    Stokes s;
    for (std::int64_t k = 1; k <= periods; ++k) s = drift->advance(k);
    sum += s.dot(ctx.start_sop);
  }
  const double want = std::exp(-8.0 * kPi * linewidth * periods * period_s);  // 0.285
  EXPECT_NEAR(sum / trials, want, 4.0 * std::sqrt((1.0 - want * want) / trials));
}

// |s| = 1 to 1e-9 over 10^6 periods, the speeds reported are those of the SOPs it
// returned, and linewidth 0 never moves.
TEST(RandomWalk, StaysOnTheSphereAndReportsItsSpeed) {
  const std::int64_t periods = 1000000;
  const TrialContext ctx = context(7, periods);
  auto drift = make_drift("random_walk", "{linewidth: 1}", ctx);
  Stokes prev = ctx.start_sop;
  double worst = 0.0, sum = 0.0, squares = 0.0, largest = 0.0;
  for (std::int64_t k = 1; k <= periods; ++k) {
    const Stokes s = drift->advance(k);
    worst = std::max(worst, std::abs(s.norm() - 1.0));
    const double a = SopSpeed::angle_between(prev, s);
    sum += a;
    squares += a * a;
    largest = std::max(largest, a);
    prev = s;
  }
  EXPECT_LT(worst, 1e-9);
  const double rms = std::sqrt(squares / periods) / 1e-6;
  EXPECT_DOUBLE_EQ(property(*drift, "rms_speed"), rms);
  EXPECT_DOUBLE_EQ(property(*drift, "max_speed"), largest / 1e-6);
  EXPECT_DOUBLE_EQ(property(*drift, "mean_speed"), sum / periods / 1e-6);
  // Small steps: the SOP moves by 2|a| sin(angle to the axis), E = 8 s^2 per period.
  EXPECT_NEAR(rms / std::sqrt(8.0 * walk_variance(1.0, 1e-6)) * 1e-6, 1.0, 0.01);

  auto still = make_drift("random_walk", "{linewidth: 0}", context(7, 100));
  for (std::int64_t k = 1; k <= 100; ++k) ASSERT_EQ(still->advance(k), Stokes(0, 0, 1));
  EXPECT_EQ(property(*still, "rms_speed"), 0.0);
}

// ---------------------------------------------------------------------------
// birefringence: the CVODE integrator on a constant rate, the OU rate, the plant.

namespace {

class ConstantRate final : public RateSource {
 public:
  explicit ConstantRate(const Eigen::Vector3d& w) : w_(w) {}
  bool rate(double, Eigen::Vector3d& out) override {
    out = w_;
    return true;
  }

 private:
  Eigen::Vector3d w_;
};

}  // namespace

// A constant Omega turns s by |Omega| t about Omega/|Omega|: CVODE's dense output at
// every control instant matches the closed form, from random starts and axes.
TEST(Birefringence, ConstantRateMatchesTheClosedFormRotation) {
  RandomStream g(StreamKey{43, 0, 0, Purpose::drift});
  for (int c = 0; c < 6; ++c) {
    const Eigen::Vector3d w = normal3(g) * 1e4;  // |w| ~ 17 krad/s
    const Stokes s0 = normal3(g).normalized();
    ConstantRate rate(w);
    RotationOde ode(rate, s0, 1e-3, OdeTolerances{1e-12, 1e-14});
    double worst = 0.0;
    for (std::int64_t k = 1; k <= 10000; ++k) {  // 10 ms, about 170 rad
      const double t = static_cast<double>(k) * 1e-6;
      const Stokes want = rotation_from_vector(w * t) * s0;
      worst = std::max(worst, (ode.at(t) - want).norm());
    }
    EXPECT_LT(worst, 1e-9) << "case " << c;
    EXPECT_LT(ode.norm_drift(), 1e-9);
    const OdeCounts n = ode.counts();
    EXPECT_GT(n.steps, 10);
    EXPECT_GE(n.rhs, n.steps);
  }
}

// The OU rate: each component's time-averaged variance is sigma^2 and its
// autocorrelation exp(-lag/tau), within 5 % — sampled over 4·10^5 tau.
TEST(Birefringence, RateIsOrnsteinUhlenbeckWithTheAskedSigmaAndTau) {
  const double sigma = 7000.0, tau = 1e-3;
  for (const int per_tau : {32, 64}) {
    OuSpline spline(sigma, tau, per_tau, RandomStream(StreamKey{44, 0, 0, Purpose::drift}));
    const double dt = tau / 8.0;
    const int n = 3200000;
    const int lags[] = {4, 8, 16};  // tau/2, tau, 2 tau
    std::vector<Eigen::Vector3d> ring(17);
    double var = 0.0, cov[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d w;
      ASSERT_TRUE(spline.rate(i * dt, w));
      ring[static_cast<std::size_t>(i % 17)] = w;
      var += w.squaredNorm();
      for (int l = 0; l < 3; ++l)
        if (i >= lags[l]) cov[l] += w.dot(ring[static_cast<std::size_t>((i - lags[l]) % 17)]);
    }
    var /= 3.0 * n;
    EXPECT_NEAR(var / (sigma * sigma), 1.0, 0.02) << "grid " << per_tau;
    for (int l = 0; l < 3; ++l) {
      const double rho = cov[l] / (3.0 * (n - lags[l])) / var;
      EXPECT_NEAR(rho / std::exp(-lags[l] * dt / tau), 1.0, 0.05) << "grid " << per_tau << " lag " << lags[l];
    }
    Eigen::Vector3d w;
    EXPECT_FALSE(spline.rate(0.0, w)) << "the window keeps only recent samples";
  }
}

// The plant's rms SOP speed is rms_speed within 5 % over many trials, |s| = 1 within
// 1e-9 over 10^6 periods (before renormalizing too), and CVODE's counts are reported.
TEST(Birefringence, RmsSpeedIsTheAskedOneAndTheStateStaysUnit) {
  for (const double rms : {1e3, 1e4, 1e5}) {
    double squares = 0.0;
    const int trials = 40;
    for (int t = 0; t < trials; ++t) {
      auto drift = make_drift("birefringence", fmt::format("{{rms_speed: {}, tau: 1e-3}}", rms),
                              context(static_cast<std::uint32_t>(t), 20000));
      for (std::int64_t k = 1; k <= 20000; ++k) drift->advance(k);
      const double got = property(*drift, "rms_speed");
      squares += got * got;
    }
    EXPECT_NEAR(std::sqrt(squares / trials) / rms, 1.0, 0.05) << "rms_speed " << rms;
  }
  const std::int64_t periods = 1000000;
  auto drift = make_drift("birefringence", "{rms_speed: 1e4, tau: 1e-3}", context(3, periods));
  double worst = 0.0;
  for (std::int64_t k = 1; k <= periods; ++k) worst = std::max(worst, std::abs(drift->advance(k).norm() - 1.0));
  EXPECT_LT(worst, 1e-12);
  // Put back on the sphere once off by max(1e-6, 10 rtol) = 1e-5 at the defaults
  // (rotation_ode.hpp); between restarts it drifts at most a step's worth beyond.
  EXPECT_LT(property(*drift, "norm_drift"), 2e-5);
  EXPECT_GT(property(*drift, "cvode_restarts"), 0.0);
  const double steps = property(*drift, "cvode_steps");
  EXPECT_GT(steps, 1000);
  EXPECT_LT(steps, periods / 4.0);
  EXPECT_GE(property(*drift, "cvode_rhs"), steps);
  EXPECT_GE(property(*drift, "cvode_rejected"), 0.0);
}

// The same trial gives the same SOPs bit for bit alone or next to others on other
// threads (its own SUNContext, its own stream).
TEST(Birefringence, TrialsAreBitwiseIdenticalAcrossThreads) {
  auto run = [](std::uint32_t trial) {
    auto drift = make_drift("birefringence", "{rms_speed: 3e4, tau: 2e-4}", context(trial, 5000));
    std::vector<Stokes> out;
    for (std::int64_t k = 1; k <= 5000; ++k) out.push_back(drift->advance(k));
    return out;
  };
  const std::vector<Stokes> alone = run(5);
  EXPECT_NE(alone, run(6));
  std::vector<std::vector<Stokes>> got(3);
  std::vector<std::thread> threads;
  for (int i = 0; i < 3; ++i)
    threads.emplace_back([&, i] {
      for (int rep = 0; rep < 3; ++rep) {
        got[static_cast<std::size_t>(i)] = run(5);
        run(static_cast<std::uint32_t>(10 + i));
      }
    });
  for (auto& th : threads) th.join();
  for (const auto& g : got) EXPECT_EQ(g, alone);
}

// tau sets how fast the SOP decorrelates: with a rotation per correlation time far
// below a radian (sigma tau << 1) the SOP diffuses on the sphere with D = sigma^2 tau,
// E[s(t).s(0)] = exp(-2 D t), sigma = rms_speed / sqrt(2).
TEST(Birefringence, TauSetsTheRotationalDiffusion) {
  const double rms = 1000.0, sigma2 = rms * rms / 2.0;
  for (const double tau : {1e-4, 4e-4}) {
    const double t = 0.5 / (2.0 * sigma2 * tau);  // where exp(-2 D t) = e^(-1/2)
    const auto periods = static_cast<std::int64_t>(t / 1e-5);
    const int trials = 200;
    double sum = 0.0;
    for (int i = 0; i < trials; ++i) {
      const TrialContext ctx = context(static_cast<std::uint32_t>(i), periods, 1e-5, Stokes(0, 1, 0));
      auto drift = make_drift("birefringence", fmt::format("{{rms_speed: {}, tau: {}}}", rms, tau), ctx);
      Stokes s;
      for (std::int64_t k = 1; k <= periods; ++k) s = drift->advance(k);
      sum += s.dot(ctx.start_sop);
    }
    // 4 standard errors (sd of one product below (1 - e^-1)^(1/2)): 0.22, where
    // ignoring tau (the default 1 ms) would give e^-5 or e^-1.25.
    EXPECT_NEAR(sum / trials, std::exp(-0.5), 4.0 * std::sqrt((1.0 - std::exp(-1.0)) / trials)) << "tau " << tau;
  }
}

// rtol and atol: tighter tolerances take more steps and land closer to a reference
// solution of the same trial (rtol 1e-12).
TEST(Birefringence, TolerancesTradeStepsForAccuracy) {
  auto final_sop = [](const std::string& tol, double& steps) {
    auto drift = make_drift("birefringence", "{rms_speed: 2e4, tau: 1e-3, " + tol + "}", context(9, 20000));
    Stokes s;
    for (std::int64_t k = 1; k <= 20000; ++k) s = drift->advance(k);
    steps = property(*drift, "cvode_steps");
    return s;
  };
  double steps_ref = 0, steps_tight = 0, steps_loose = 0;
  const Stokes ref = final_sop("rtol: 1e-12, atol: 1e-14", steps_ref);
  const Stokes tight = final_sop("rtol: 1e-9, atol: 1e-11", steps_tight);
  const Stokes loose = final_sop("rtol: 1e-5, atol: 1e-7", steps_loose);
  EXPECT_LT((tight - ref).norm(), (loose - ref).norm());
  EXPECT_LT((tight - ref).norm(), 1e-6);
  EXPECT_LT(steps_loose, steps_tight);
  EXPECT_LT(steps_tight, steps_ref);
}

// grid: the OU samples per tau (the spline's knots); a finer grid gives another path
// of the same process (rms speed still as asked) and more steps (more knots).
TEST(Birefringence, GridSetsTheSampleSpacing) {
  EXPECT_DOUBLE_EQ(OuSpline(1.0, 1e-3, 32, RandomStream()).grid_step(), 1e-3 / 32);
  EXPECT_DOUBLE_EQ(OuSpline(1.0, 2e-3, 64, RandomStream()).grid_step(), 2e-3 / 64);
  double steps[2] = {0, 0};
  Stokes last[2];
  for (int g = 0; g < 2; ++g) {
    auto drift = make_drift("birefringence", fmt::format("{{grid: {}}}", g ? 128 : 32), context(4, 20000));
    for (std::int64_t k = 1; k <= 20000; ++k) last[g] = drift->advance(k);
    steps[g] = property(*drift, "cvode_steps");
  }
  EXPECT_NE(last[0], last[1]);
  EXPECT_GT(steps[1], steps[0]);
}

// ---------------------------------------------------------------------------
// static sop: random, and the random target schedule: uniform on the sphere.

namespace {
// Mean and second moments of SOPs that should be uniform: E[s] = 0, E[s_i^2] = 1/3.
void expect_uniform(const std::vector<Stokes>& v, const std::string& what) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
  for (const Stokes& s : v) {
    EXPECT_NEAR(s.norm(), 1.0, 1e-15);
    mean += s;
    sq += s.cwiseProduct(s);
  }
  const double n = static_cast<double>(v.size());
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(mean[i] / n, 0.0, 4.0 * std::sqrt(1.0 / 3.0 / n)) << what;
    EXPECT_NEAR(sq[i] / n, 1.0 / 3.0, 4.0 * std::sqrt(4.0 / 45.0 / n)) << what;  // Var(s_i^2) = 1/5 - 1/9
  }
}
}  // namespace

TEST(StaticDrift, RandomSopIsUniformPerTrialAndHeld) {
  std::vector<Stokes> firsts;
  for (std::uint32_t t = 0; t < 20000; ++t) {
    auto drift = make_drift("static", "{sop: random}", context(t, 10));
    const Stokes s = drift->advance(1);
    for (std::int64_t k = 2; k <= 10; ++k) ASSERT_EQ(drift->advance(k), s);
    EXPECT_EQ(property(*drift, "rms_speed"), 0.0);
    firsts.push_back(s);
  }
  expect_uniform(firsts, "static sop: random");
  auto start = make_drift("static", "{sop: start}", context(0, 10, 1e-6, Stokes(0, 0.6, 0.8)));
  EXPECT_EQ(start->advance(1), Stokes(0, 0.6, 0.8));
}

TEST(RandomTargets, EveryDrawsAUniformTarget) {
  for (const int every : {1, 7}) {
    TrialContext ctx;
    ctx.rng = RandomStream(StreamKey{45, 0, 0, Purpose::targets});
    auto t = registry()
                 .targets.build("random", parse_yaml(fmt::format("{{every: {}}}", every), "test"), Where{"test", "t"})
                 .make(ctx);
    std::vector<Stokes> draws;
    Stokes held(0, 0, 0);
    for (std::int64_t k = 1; k <= 20000 * every; ++k) {
      const Stokes s = t->advance(k);
      if ((k - 1) % every == 0) {
        EXPECT_NE(s, held);
        draws.push_back(s);
        held = s;
      } else {
        ASSERT_EQ(s, held) << "changed off schedule at " << k;
      }
    }
    expect_uniform(draws, fmt::format("random targets every {}", every));
  }
}

// The SOP speed's angle: against atan2 in long double for angles from 1e-12 rad to pi,
// around the series' switch at chord 0.05 and at the antipode.
TEST(SopSpeed, AngleIsAccurateAtEveryScale) {
  RandomStream g(StreamKey{46, 0, 0, Purpose::drift});
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const Stokes a = normal3(g).normalized();
    const Eigen::Vector3d axis = a.cross(normal3(g)).normalized();
    const double theta = i % 4 == 0   ? 0.05 * (0.9 + 0.2 * g.uniform())  // around the switch
                         : i % 4 == 1 ? kPi * (1.0 - 1e-9 * g.uniform())  // near the antipode
                                      : std::pow(10.0, -12.0 + 12.5 * g.uniform());
    const Stokes b = (rotation_from_vector(theta * axis) * a).normalized();
    const Eigen::Matrix<long double, 3, 1> la = a.cast<long double>(), lb = b.cast<long double>();
    // Below a right angle from the chord (the cross product cancels), beyond from atan2.
    const long double chord = (la - lb).norm();
    const long double ref = chord < 1.0L ? 2.0L * std::asin(chord / 2.0L) : std::atan2(la.cross(lb).norm(), la.dot(lb));
    const double err = static_cast<double>(std::abs(SopSpeed::angle_between(a, b) - ref) / std::max(ref, 1e-300L));
    worst = std::max(worst, err);
  }
  EXPECT_LT(worst, 1e-10);
  EXPECT_EQ(SopSpeed::angle_between(Stokes(0, 0, 1), Stokes(0, 0, 1)), 0.0);
  EXPECT_DOUBLE_EQ(SopSpeed::angle_between(Stokes(0, 0, 1), Stokes(0, 0, -1)), kPi);
}

// ---------------------------------------------------------------------------
// waveplates: the SOP speed against the closed forms of its header.

namespace {
// The mean over trials of each trial's squared rms SOP speed.
double mean_square_speed(const std::string& params, int trials, std::int64_t periods, bool random_launch) {
  RandomStream launches(StreamKey{47, 0, 0, Purpose::drift});
  double sum = 0.0;
  for (int t = 0; t < trials; ++t) {
    Stokes launch(0, 0, 1);
    if (random_launch) {
      const double z = 2.0 * launches.uniform() - 1.0, phi = 2.0 * kPi * launches.uniform();
      launch = Stokes(std::sqrt(1.0 - z * z) * std::cos(phi), std::sqrt(1.0 - z * z) * std::sin(phi), z);
    }
    auto drift = make_drift("waveplates", params, context(static_cast<std::uint32_t>(t), periods, 1e-6, launch));
    for (std::int64_t k = 1; k <= periods; ++k) drift->advance(k);
    const double v = property(*drift, "rms_speed");
    sum += v * v;
  }
  return sum / trials;
}
}  // namespace

// One section launched at a pole: E[speed^2] = 4 D / T (the retardance averaged over
// trials: E[sin^2 phi] = 1/2 — the trial-to-trial spread sets the 3 % tolerance).
TEST(Waveplates, OneSectionMatchesItsClosedForm) {
  for (const double d : {0.1, 1.0}) {
    const double got = mean_square_speed(fmt::format("{{sections: 1, diffusion: {}}}", d), 4000, 200, false);
    EXPECT_NEAR(got / (4.0 * d / 1e-6), 1.0, 0.03) << "diffusion " << d;
  }
}

// N sections from a uniformly random launch: E[speed^2] = 32 N D / (3 T), so the rms
// speed grows as sqrt(N D); D = 0 holds the SOP.
TEST(Waveplates, ManySectionsMatchTheirClosedForm) {
  for (const int n : {10, 100}) {
    const double got = mean_square_speed(fmt::format("{{sections: {}, diffusion: 0.1}}", n), 300, 200, true);
    EXPECT_NEAR(got / (32.0 * n * 0.1 / (3.0 * 1e-6)), 1.0, 0.05) << n << " sections";
  }
  auto still = make_drift("waveplates", "{sections: 20, diffusion: 0}", context(1, 50));
  const Stokes first = still->advance(1);
  for (std::int64_t k = 2; k <= 50; ++k) ASSERT_EQ(still->advance(k), first);
  EXPECT_EQ(property(*still, "max_speed"), 0.0) << "period 1 moves from the fiber's output at t = 0";
}

// The walk's step (plants/czegledi_step.hpp) rotates by Rodrigues' formula with series
// below |2a| = 0.1 and trigonometry above: on both sides of that switch and at its edge,
// on random SOPs, it agrees with the quaternion rotation by 2a to 1e-14 and stays unit.
TEST(RandomWalk, StepIsTheRotationByTwiceTheDrawnVector) {
  RandomStream g(StreamKey{45, 0, 0, Purpose::drift});
  for (const double sigma : {1e-6, 1e-3, 0.02, 0.0249, 0.0251, 0.2, 1.0}) {
    for (int i = 0; i < 200; ++i) {
      const Stokes s = normal3(g).normalized();
      RandomStream a = g, b = g;  // the same three draws for the step and for the reference
      const CzeglediStep step = czegledi_step(a, sigma, s);
      const double x = 2.0 * sigma * ziggurat_normal(b), y = 2.0 * sigma * ziggurat_normal(b),
                   z = 2.0 * sigma * ziggurat_normal(b);
      const Stokes want = rotation_from_vector(Eigen::Vector3d(x, y, z)) * s;
      ASSERT_LT((step.next - want).norm(), 1e-14) << "sigma " << sigma;
      ASSERT_NEAR(step.angle_sq, x * x + y * y + z * z, 1e-15 * (1.0 + step.angle_sq));
      ASSERT_NEAR(step.next.norm(), 1.0, 1e-15);
      g = a;
    }
  }
}
