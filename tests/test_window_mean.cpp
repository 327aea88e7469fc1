// The integrating polarimeter: the mean Stokes vector over the end of a period
// (framework/loop/window_mean.hpp) against the closed form of a steady rotation, exact
// for what its interpolant holds, finite in its degenerate cases; and in a trial, where
// a moving SOP reads with DOP < 1 and the noise moves only the reading's direction.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/core/rotation.hpp"
#include "framework/engine/trial_factory.hpp"
#include "framework/loop/window_mean.hpp"

using namespace poltrack;

namespace {

Stokes random_unit(std::mt19937_64& g) {
  std::normal_distribution<double> n;
  return Stokes(n(g), n(g), n(g)).normalized();
}

// s(f) = rotation by phi f about `axis` of s0, at n + 1 equally spaced instants.
std::vector<Stokes> rotation_nodes(const Stokes& axis, const Stokes& s0, double phi, int n) {
  std::vector<Stokes> s;
  for (int i = 0; i <= n; ++i) s.push_back(rotation_from_vector(axis * (phi * i / n)) * s0);
  return s;
}

// Its mean over the last w of the period: the part along the axis stays; the part
// across it turns to the window's middle, 1 - w / 2, and shrinks by sinc(phi w / 2).
Stokes rotation_mean(const Stokes& axis, const Stokes& s0, double phi, double w) {
  const Stokes along = axis.dot(s0) * axis;
  const double x = phi * w / 2.0;
  const double sinc = x == 0.0 ? 1.0 : std::sin(x) / x;
  return along + sinc * (rotation_from_vector(axis * (phi * (1.0 - w / 2.0))) * (s0 - along));
}

}  // namespace

TEST(WindowMean, SteadyRotationMatchesItsClosedForm) {
  std::mt19937_64 g(31);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int c = 0; c < 2000; ++c) {
    const Stokes axis = random_unit(g), s0 = random_unit(g);
    const double phi = 1.5 * u(g), w = c % 4 == 0 ? 1.0 : 0.01 + 0.99 * u(g);
    const Stokes got = window_mean(rotation_nodes(axis, s0, phi, 8), w);
    const Stokes want = rotation_mean(axis, s0, phi, w);
    // The interpolant's error: phi^3 / 8^3 per panel at most, less for short windows.
    EXPECT_LT((got - want).norm(), 2e-3 * phi * phi * phi + 1e-14) << "phi " << phi << " window " << w;
  }
}

// Quadratics are what each panel's interpolant holds: their mean is exact.
TEST(WindowMean, ExactForQuadraticsAndConstants) {
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int c = 0; c < 200; ++c) {
    const Stokes a = random_unit(g), b = random_unit(g), q = random_unit(g);
    const double w = c == 0 ? 1.0 : u(g) + 1e-3;
    std::vector<Stokes> nodes;
    for (int i = 0; i <= 16; ++i) {
      const double f = i / 16.0;
      nodes.push_back(a + f * b + f * f * q);
    }
    // The mean over [1 - w, 1] of a + f b + f^2 q.
    const double lo = 1.0 - w;
    const Stokes want = a + (1.0 - lo * lo) / (2.0 * w) * b + (1.0 - lo * lo * lo) / (3.0 * w) * q;
    EXPECT_LT((window_mean(nodes, w) - want).norm(), 1e-13);
    EXPECT_LT((window_mean(std::vector<Stokes>(9, a), w) - a).norm(), 4e-15);
  }
}

TEST(WindowMean, DegenerateWindowsAreFinite) {
  const std::vector<Stokes> nodes = rotation_nodes(Stokes(0, 0, 1), Stokes(1, 0, 0), 1.0, 2);
  for (double w : {1e-300, 1e-12, 0.5, 1.0}) {
    const Stokes m = window_mean(nodes, w);
    EXPECT_TRUE(m.allFinite()) << w;
    EXPECT_LE(m.norm(), 1.0 + 1e-12) << w;
  }
  EXPECT_LT((window_mean(nodes, 1e-12) - nodes.back()).norm(), 1e-9) << "a short window reads the end";
  // A full turn within the window: the mean across the axis is zero, a finite reading.
  const std::vector<Stokes> turn = rotation_nodes(Stokes(0, 0, 1), Stokes(1, 0, 0), 2.0 * std::numbers::pi, 64);
  EXPECT_LT(window_mean(turn, 1.0).norm(), 1e-6);
}

namespace {

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

// The readings of 20 periods on a great circle at 1 rad a period, voltages held.
std::vector<Stokes> readings(const std::string& polarimeter) {
  const std::string yaml =
      "experiment: window\nseed: 3\ntrials: 1\nperiods: 20\nscenario:\n  drift: {plant: scrambler, rate: 1.0e6, "
      "precession: 0}\n  targets: {plant: fixed}\n  polarimeter: " +
      polarimeter + "\nstrategies:\n  - {strategy: hold}\n";
  const ExperimentConfig cfg = parse_experiment(yaml, "window.yaml", registry());
  PreparedTrial t = make_trial(cfg, TrialKey{0, 0, 0});
  std::vector<Stokes> out;
  const Voltages v = t.environment->initial_voltages();
  for (int k = 0; k < 20; ++k) out.push_back(t.environment->measure(v, Phase::hold).sop);
  return out;
}

}  // namespace

// On a great circle the reading's length is sinc(phi w / 2): 0.9589 over a whole period
// of 1 rad, 0.9896 over half of it; without a window every reading is a unit vector.
TEST(IntegratingPolarimeter, AMovingSopReadsWithDopBelowOne) {
  const std::vector<Stokes> sample = readings("{noise: 0}"), whole = readings("{noise: 0, window: 1}"),
                            half = readings("{noise: 0, window: 0.5}");
  for (std::size_t k = 0; k < sample.size(); ++k) {
    EXPECT_NEAR(sample[k].norm(), 1.0, 1e-12);
    EXPECT_NEAR(whole[k].norm(), std::sin(0.5) / 0.5, 2e-4) << k;
    EXPECT_NEAR(half[k].norm(), std::sin(0.25) / 0.25, 2e-4) << k;
    // The mean points to the window's middle: half a radian back for the whole period.
    EXPECT_NEAR(std::acos(std::clamp(whole[k].normalized().dot(sample[k]), -1.0, 1.0)), 0.5, 1e-3) << k;
  }
}

TEST(IntegratingPolarimeter, NoiseMovesTheDirectionOnly) {
  const std::vector<Stokes> exact = readings("{noise: 0, window: 1}"), noisy = readings("{noise_deg: 2, window: 1}");
  double moved = 0.0;
  for (std::size_t k = 0; k < exact.size(); ++k) {
    EXPECT_NEAR(noisy[k].norm(), exact[k].norm(), 1e-12) << k;
    moved += (noisy[k] - exact[k]).norm();
  }
  EXPECT_GT(moved, 0.01) << "the noise is applied";
}
