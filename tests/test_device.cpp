#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "framework/hardware/device.hpp"

using namespace poltrack;

namespace {
const StageParams kRef{-10.5, 9.5, -0.5, 0.5};
constexpr double kPi = std::numbers::pi;

// (alpha, delta) of the retardation vector, as the inverse of the drive equations.
void plate_of(const Eigen::Vector3d& g, double& alpha, double& delta) {
  alpha = std::atan2(g.y(), g.x());
  delta = g.head<2>().norm() / (2.0 * kPi);
}
}  // namespace

TEST(Device, VoltagesToPlateToVoltagesRoundTrip) {
  std::mt19937_64 gen(12345);
  std::uniform_real_distribution<double> volts(-70.0, 70.0), par(-1.0, 1.0);
  const Device dev({kRef}, 70.0);
  double worst = 0.0;
  for (int i = 0; i < 100000; ++i) {
    Voltages v = Voltages::zeros(1);
    if (i % 4 == 0) {
      // delta near 0: voltages within a few microvolts of the biases.
      v[0] = kRef.va_bias + 1e-6 * par(gen);
      v[1] = kRef.vc_bias + 1e-6 * par(gen);
    } else if (i % 4 == 1) {
      // delta near 1: pick a plate with delta in (0.999, 1.001).
      Voltages w = Voltages::zeros(1);
      dev.drive(0, kPi * par(gen), 1.0 + 1e-3 * par(gen), w);
      v = w;
    } else {
      v[0] = volts(gen);
      v[1] = volts(gen);
    }
    double alpha, delta;
    plate_of(dev.retardation(0, v.va(0), v.vc(0)), alpha, delta);
    Voltages back = Voltages::zeros(1);
    dev.drive(0, alpha, delta, back);
    worst = std::max({worst, std::abs(back[0] - v[0]), std::abs(back[1] - v[1])});
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(Device, ExactZeroRetardationAtTheBiases) {
  const Device dev({kRef}, 70.0);
  EXPECT_EQ(dev.retardation(0, kRef.va_bias, kRef.vc_bias).norm(), 0.0);
  Voltages v = Voltages::zeros(1);
  dev.drive(0, 1.234, 0.0, v);
  EXPECT_EQ(v[0], kRef.va_bias);
  EXPECT_EQ(v[1], kRef.vc_bias);
  const Stokes s(0.6, 0.0, 0.8);
  EXPECT_LT((dev.apply(v, s) - s).norm(), 1e-15);
}

TEST(Device, LinearRetardationMatchesDriveEquations) {
  std::mt19937_64 gen(777);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    StageParams p{-12.0 + 4.0 * u(gen), 8.0 + 3.0 * u(gen), u(gen) - 0.5, u(gen) - 0.5};
    if (i % 2) p.v_pi = -p.v_pi;  // the sign convention may flip
    const double alpha = 2.0 * kPi * u(gen) - kPi;
    const double delta = 1.5 * u(gen);
    // The data-sheet drive equations, written out independently of Device::drive.
    const double va = 2 * p.v0 * delta * std::sin(alpha) - p.v_pi * delta * std::cos(alpha) + p.va_bias;
    const double vc = 2 * p.v0 * delta * std::sin(alpha) + p.v_pi * delta * std::cos(alpha) + p.vc_bias;
    const Device dev({p}, 1e9);
    const Eigen::Vector3d g = dev.retardation(0, va, vc);
    const Eigen::Vector3d expect = 2 * kPi * delta * Eigen::Vector3d(std::cos(alpha), std::sin(alpha), 0);
    ASSERT_LT((g - expect).norm(), 1e-12) << i;
    EXPECT_EQ(g.z(), 0.0);
  }
}

TEST(Device, StageRotatesAboutItsRetardationVector) {
  // A quarter-wave plate with its axis along s1 maps diagonal (s2) to circular (s3).
  const Device dev({kRef}, 70.0);
  Voltages v = Voltages::zeros(1);
  dev.drive(0, 0.0, 0.25, v);
  const Stokes out = dev.apply(v, Stokes(0, 1, 0));
  EXPECT_LT((out - Stokes(0, 0, 1)).norm(), 1e-14);
  EXPECT_LT((dev.invert(v, out) - Stokes(0, 1, 0)).norm(), 1e-14);
}

TEST(Device, StagesComposeInOrder) {
  const Device dev({kRef, StageParams{-9.0, 11.0, 0.2, -0.3}}, 70.0);
  Voltages v = Voltages::zeros(2);
  dev.drive(0, 0.0, 0.25, v);        // s2 -> s3 about s1
  dev.drive(1, kPi / 2.0, 0.25, v);  // then s3 -> s1 about s2
  EXPECT_LT((dev.apply(v, Stokes(0, 1, 0)) - Stokes(1, 0, 0)).norm(), 1e-14);
}

TEST(Device, SaturatesAtTheDriverLimit) {
  const Device dev({kRef}, 70.0);
  Voltages v = Voltages::zeros(1);
  v[0] = 100.0;
  v[1] = -1e9;
  const Voltages s = dev.saturate(v);
  EXPECT_EQ(s[0], 70.0);
  EXPECT_EQ(s[1], -70.0);
}

TEST(Device, ValidatesStageParameters) {
  EXPECT_TRUE(kRef.validate().empty());
  EXPECT_FALSE((StageParams{0.0, 9.5, 0, 0}).validate().empty());
  EXPECT_FALSE((StageParams{-10.5, 0.0, 0, 0}).validate().empty());
  EXPECT_FALSE((StageParams{-10.5, 9.5, std::nan(""), 0}).validate().empty());
}
