// The predictive tracker's online estimate of its input's motion (strategies/
// motion_noise.hpp): known diffusions, rate random walks and measurement noises are
// recovered from simulated estimates, and a steady rotation shows no diffusion.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "framework/core/rotation.hpp"
#include "strategies/motion_noise.hpp"

using namespace poltrack;

namespace {

constexpr double kT = 1e-6;  // s

// n estimates of an SOP moved each period by a rate w (a random walk of q_w per axis)
// plus a diffusion (q_s per axis), each read with sigma per axis; fed to `m`.
void simulate(MotionNoise& m, int n, double q_s, double q_w, double sigma, Eigen::Vector3d w, unsigned seed,
              int gap_every = 0) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> normal;
  auto gauss3 = [&](double sd) { return Eigen::Vector3d(sd * normal(g), sd * normal(g), sd * normal(g)); };
  Stokes s(0.0, 0.0, 1.0);
  for (int k = 0; k < n; ++k) {
    w += gauss3(std::sqrt(q_w * kT));
    s = (rotation_from_vector(w * kT + gauss3(std::sqrt(q_s * kT))) * s).normalized();
    if (gap_every > 0 && k % gap_every == 0) {
      m.gap();
      continue;
    }
    m.add((rotation_from_vector(gauss3(sigma)) * s).normalized());
  }
}

}  // namespace

TEST(MotionNoise, RecoversTheDiffusionOfARandomWalkWhateverTheNoise) {
  for (double sigma : {0.0, 1e-3, 4.4e-3}) {
    MotionNoise m(1e9);        // an equal-weight mean over the whole run
    const double q_s = 450.0;  // rad^2/s: Czegledi's walk at 17.9 Hz
    simulate(m, 200000, q_s, 0.0, sigma, Eigen::Vector3d::Zero(), 1);
    // The tangent part of a 3-D diffusion: 2 of its 3 axes move the SOP.
    EXPECT_NEAR(m.sop_noise(kT), std::sqrt(q_s), 0.1 * std::sqrt(q_s)) << sigma;
    EXPECT_LT(m.rate_noise(kT), 0.2 * std::sqrt(q_s) / kT) << "no persistent rate";
  }
}

TEST(MotionNoise, ASteadyRotationHasNoDiffusion) {
  MotionNoise m(4096);
  simulate(m, 100000, 0.0, 0.0, 4.4e-3, Eigen::Vector3d(0.3, -0.2, 1.0e5), 2);
  // Sampling noise of the 4096-estimate mean: about 0.3 sigma^2 per sample, i.e. 1 rad/sqrt(s) here.
  EXPECT_LT(m.sop_noise(kT), 3.0);
  EXPECT_EQ(m.samples(), 100000 - 4);
}

// A great circle whose speed is a random walk (q_w along the path, none across): the
// estimate is per tangent axis, so it reads half the variance, sqrt(q_w / 2). (On a
// small circle the path's curvature turns the increments and reads as rate noise too:
// the estimate then errs towards a livelier filter.)
TEST(MotionNoise, RecoversTheRandomWalkOfTheRate) {
  MotionNoise m(1e9);
  const double q_w = 1e11;  // (rad/s)^2/s: about 100 krad/s after 0.1 s, a turn of 0.1 rad a period
  std::mt19937_64 g(3);
  std::normal_distribution<double> normal;
  Stokes s(1.0, 0.0, 0.0);
  double rate = 2e4;  // rad/s about s3: s stays on the equator
  for (int k = 0; k < 100000; ++k) {
    rate += std::sqrt(q_w * kT) * normal(g);
    s = (rotation_from_vector(Eigen::Vector3d(0.0, 0.0, rate * kT)) * s).normalized();
    m.add(
        (rotation_from_vector(Eigen::Vector3d(1e-4 * normal(g), 1e-4 * normal(g), 1e-4 * normal(g))) * s).normalized());
  }
  EXPECT_NEAR(m.rate_noise(kT), std::sqrt(q_w / 2), 0.1 * std::sqrt(q_w / 2));
  EXPECT_LT(m.sop_noise(kT), 1.0) << "no diffusion";
}

TEST(MotionNoise, GapsRestartTheDifferencesAndNoValueIsEverNegativeOrNaN) {
  MotionNoise m(64);
  EXPECT_EQ(m.sop_noise(kT), 0.0);  // nothing seen yet
  EXPECT_EQ(m.rate_noise(kT), 0.0);
  simulate(m, 1000, 100.0, 0.0, 1e-3, Eigen::Vector3d::Zero(), 4, 10);
  // 100 runs of 9 estimates, of which the first 4 of each start the chain again.
  EXPECT_EQ(m.samples(), 100 * 5);
  for (int i = 0; i < 1000; ++i) m.add(Stokes(0.0, 0.0, 1.0));  // a frozen input
  EXPECT_GE(m.sop_noise(kT), 0.0);
  EXPECT_TRUE(std::isfinite(m.rate_noise(kT)));
  m.add(Stokes(0.0, 0.0, -1.0));  // an antipodal jump: a zero cross product, still finite
  EXPECT_TRUE(std::isfinite(m.sop_noise(kT)) && std::isfinite(m.rate_noise(kT)));
}

// The running means are, over the first `memory` samples, the plain means of
// g_k . g_(k-lag) recomputed here from their definition (g_k the second difference of
// the estimates' increments d_k = z_(k-1) x z_k), and the noises their closed forms.
TEST(MotionNoise, TheFirstMeansAreThePlainMeansOfTheDefinition) {
  std::mt19937_64 gen(31);
  std::normal_distribution<double> n01;
  const int memory = 50;
  MotionNoise m(memory);
  std::vector<Stokes> z;
  Stokes s(0.0, 0.0, 1.0);
  for (int k = 0; k < memory + 3; ++k) {
    s = (rotation_from_vector(Eigen::Vector3d(0.01 + 3e-3 * n01(gen), 3e-3 * n01(gen), 3e-3 * n01(gen))) * s)
            .normalized();
    z.push_back(s);
    m.add(s);
  }
  std::vector<Stokes> g;
  for (std::size_t k = 2; k < z.size(); ++k) g.push_back(z[k - 1].cross(z[k]) - z[k - 2].cross(z[k - 1]));
  double sum[3] = {0.0, 0.0, 0.0};
  int samples = 0;
  for (std::size_t k = 2; k < g.size(); ++k, ++samples)
    for (int lag = 0; lag < 3; ++lag) sum[lag] += g[k].dot(g[k - static_cast<std::size_t>(lag)]);
  ASSERT_EQ(m.samples(), samples);
  ASSERT_LT(samples, memory);  // every sample within the equal-weight start
  double c[3];
  for (int lag = 0; lag < 3; ++lag) {
    c[lag] = sum[lag] / samples;
    EXPECT_NEAR(m.autocovariance(lag), c[lag], 1e-12 * std::abs(sum[0] / samples)) << "lag " << lag;
  }
  EXPECT_NEAR(m.sop_noise(kT), std::sqrt(std::max(0.0, -c[1] - 4.0 * c[2]) * 0.5 / kT), 1e-6 * m.sop_noise(kT) + 1e-9);
  EXPECT_NEAR(m.rate_noise(kT), std::sqrt(std::max(0.0, c[0] + 2.0 * c[1] + 2.0 * c[2]) * 0.5 / (kT * kT * kT)),
              1e-6 * m.rate_noise(kT) + 1e-9);
}
