#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "framework/core/rotation.hpp"
#include "framework/hardware/device.hpp"
#include "tests/random_cases.hpp"

using namespace poltrack;
using test::random_sop;

namespace {
constexpr double kPi = std::numbers::pi;

// Maps `from` onto `to` with the rotation step, checking the axis is equatorial
// and the result finite; returns the landing error.
double landing_error(const Stokes& from, const Stokes& to) {
  const EquatorialRotation r = equatorial_rotation(from, to);
  EXPECT_TRUE(std::isfinite(r.theta) && all_finite(r.axis));
  EXPECT_EQ(r.axis.z(), 0.0);
  EXPECT_NEAR(r.axis.norm(), 1.0, 1e-15);
  EXPECT_GE(r.theta, 0.0);
  EXPECT_LE(r.theta, kPi + 1e-15);
  return (r.rotation() * from - to).norm();
}
}  // namespace

TEST(RotationStep, MapsRandomPairsOntoTarget) {
  std::mt19937_64 gen(2016);
  double worst = 0.0;
  for (int i = 0; i < 100000; ++i) worst = std::max(worst, landing_error(random_sop(gen), random_sop(gen)));
  EXPECT_LT(worst, 1e-12);
}

TEST(RotationStep, MapsNearDegeneratePairsOntoTarget) {
  std::mt19937_64 gen(99);
  std::uniform_real_distribution<double> tiny(-1e-9, 1e-9);
  double worst = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const Stokes s = random_sop(gen);
    // Nearly equal, nearly antipodal, nearly mirrored through the equator (d almost along s3).
    const Stokes near_equal = (s + Stokes(tiny(gen), tiny(gen), tiny(gen))).normalized();
    const Stokes near_anti = (-s + Stokes(tiny(gen), tiny(gen), tiny(gen))).normalized();
    const Stokes mirror = Stokes(s.x() + tiny(gen), s.y() + tiny(gen), -s.z()).normalized();
    worst = std::max({worst, landing_error(s, near_equal), landing_error(s, near_anti), landing_error(s, mirror)});
  }
  // Conditioning, not a defect: when both states lie within r of the equatorial axis the
  // only equatorial rotation runs on a circle of radius r, and the 1e-16 mismatch of
  // |from| and |to| becomes a landing error of about 1e-16 / r (r ~ 1e-4 here).
  EXPECT_LT(worst, 1e-11);
}

TEST(RotationStep, DegenerateCases) {
  const Stokes z(0, 0, 1), mz(0, 0, -1), x(1, 0, 0), d(0.6, 0.0, 0.8);
  // Equal states: zero rotation.
  for (const Stokes& s : {z, mz, x, d}) {
    EXPECT_LT(landing_error(s, s), 1e-15);
    EXPECT_EQ(equatorial_rotation(s, s).theta, 0.0);
  }
  // Antipodal states, including pole to pole.
  for (const Stokes& s : {z, mz, x, d, Stokes(0, -1, 0)}) EXPECT_LT(landing_error(s, -s), 1e-15);
  // t - s parallel to s3 (mirror images through the equator).
  EXPECT_LT(landing_error(d, Stokes(0.6, 0.0, -0.8)), 1e-15);
  EXPECT_LT(landing_error(Stokes(0, 0.6, -0.8), Stokes(0, 0.6, 0.8)), 1e-15);
  // From a pole to the equator and back.
  EXPECT_LT(landing_error(z, x), 1e-15);
  EXPECT_LT(landing_error(x, mz), 1e-15);
  EXPECT_LT(landing_error(z, Stokes(0, -1, 0)), 1e-15);
}

TEST(RotationStep, PlateAnglesDescribeTheRotation) {
  std::mt19937_64 gen(3);
  for (int i = 0; i < 1000; ++i) {
    const EquatorialRotation r = equatorial_rotation(random_sop(gen), random_sop(gen));
    EXPECT_NEAR(r.delta(), r.theta / (2 * kPi), 1e-16);
    EXPECT_GE(r.delta(), 0.0);
    EXPECT_LE(r.delta(), 0.5 + 1e-15);
    EXPECT_NEAR(std::cos(r.alpha()), r.axis.x(), 1e-15);
    EXPECT_NEAR(std::sin(r.alpha()), r.axis.y(), 1e-15);
  }
}

TEST(RotationStep, RealizedByTheDevice) {
  // The plate from the rotation step, driven into a stage with the same
  // parameters, lands the input on the target.
  const Device dev({StageParams{}}, 70.0);
  std::mt19937_64 gen(4);
  double worst = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const Stokes s = random_sop(gen), t = random_sop(gen);
    const EquatorialRotation r = equatorial_rotation(s, t);
    Voltages v = Voltages::zeros(1);
    dev.drive(0, r.alpha(), r.delta(), v);
    worst = std::max(worst, (dev.apply(v, s) - t).norm());
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(StateEstimator, InvertsTheDeviceWithTrueParameters) {
  const Device dev({StageParams{}}, 70.0);
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> volts(-70.0, 70.0);
  double worst = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const Stokes s_in = random_sop(gen);
    Voltages v = Voltages::zeros(1);
    v[0] = volts(gen);
    v[1] = volts(gen);
    worst = std::max(worst, (dev.invert(v, dev.apply(v, s_in)) - s_in).norm());
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(Rotation, FromVectorIsAccurateNearZero) {
  for (double a : {0.0, 1e-300, 1e-12, 1e-6, 9.9e-5, 1e-4, 1e-3, 1.0, kPi}) {
    const Eigen::Quaterniond q = rotation_from_vector(a * Eigen::Vector3d(0, 0, 1));
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_NEAR(2 * std::atan2(q.vec().norm(), q.w()), a, 1e-15 + 1e-15 * a);
  }
}

TEST(Errors, MeasuresAgree) {
  EXPECT_DOUBLE_EQ(angle_from_chord(0.0), 0.0);
  EXPECT_DOUBLE_EQ(angle_from_chord(2.0), kPi);
  EXPECT_DOUBLE_EQ(angle_from_chord(2.0 + 1e-15), kPi);
  EXPECT_NEAR(angle_from_chord(std::sqrt(2.0)), kPi / 2, 1e-15);
  // The fraction of power lost behind the target's polarizer is (1 - cos angle)/2.
  for (double c : {0.01, 0.1, 0.5, 1.0, 1.9}) {
    const double lost = (1 - std::cos(angle_from_chord(c))) / 2;
    EXPECT_NEAR(penalty_db_from_chord(c), -10 * std::log10(1 - lost), 1e-12);
  }
  EXPECT_EQ(penalty_db_from_chord(2.0), kMaxPenaltyDb);  // antipodal: finite, capped
  EXPECT_EQ(penalty_db_from_chord(2.0 + 1e-15), kMaxPenaltyDb);
  EXPECT_LT(penalty_db_from_chord(2.0 - 1e-6), kMaxPenaltyDb);
  EXPECT_EQ(penalty_db_from_chord(0.0), 0.0);
}

TEST(Errors, NormalizeRejectsMissingReadings) {
  const Stokes fallback(1, 0, 0);
  Stokes out;
  EXPECT_FALSE(normalize_sop(Stokes(0, 0, 0), fallback, out));
  EXPECT_EQ(out, fallback);
  EXPECT_FALSE(normalize_sop(Stokes(std::nan(""), 0, 1), fallback, out));
  EXPECT_FALSE(normalize_sop(Stokes(HUGE_VAL, 0, 1), fallback, out));
  EXPECT_FALSE(normalize_sop(Stokes(1e-310, 0, 0), fallback, out));
  EXPECT_TRUE(normalize_sop(Stokes(0, 2, 0), fallback, out));
  EXPECT_EQ(out, Stokes(0, 1, 0));
}
