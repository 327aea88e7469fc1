// Continuous time, first part: the input SOP between control instants (Drift::within).
// The great circle at constant speed (core/geodesic.hpp) on random and degenerate pairs,
// the default of every plant against it, and the scrambler's closed form against the
// same scrambler sampled on a clock N times finer.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "framework/core/geodesic.hpp"
#include "tests/plant_support.hpp"

namespace poltrack {
namespace {

double angle(const Stokes& a, const Stokes& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

Stokes random_sop(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  return Stokes(n(rng), n(rng), n(rng)).normalized();
}

TEST(DenseOutput, SlerpKeepsToTheGreatCircleAtConstantSpeed) {
  std::mt19937_64 rng(20261224);
  std::uniform_real_distribution<double> u;
  for (int i = 0; i < 20000; ++i) {
    const Stokes a = random_sop(rng);
    // Random pairs, and pairs close together (down to 1e-9 rad) and nearly antipodal.
    Stokes b = random_sop(rng);
    if (i % 3 == 1) b = slerp_sop(a, b, std::pow(10.0, -9.0 * u(rng)));
    if (i % 3 == 2) b = (-a + std::pow(10.0, -9.0 * u(rng)) * random_sop(rng)).normalized();
    const double omega = angle(a, b), f = u(rng);
    const Stokes s = slerp_sop(a, b, f);
    ASSERT_TRUE(std::isfinite(s.norm())) << i;
    EXPECT_NEAR(s.norm(), 1.0, 1e-15) << i;
    EXPECT_NEAR(angle(a, s), f * omega, 1e-9) << i;
    // Near antipodes the great circle itself is ill-conditioned: its normal a x b has a
    // relative error of about 1e-16 / (pi - omega).
    const double conditioning = 1e-15 / (std::numbers::pi - omega);
    EXPECT_NEAR(angle(s, b), (1.0 - f) * omega, 1e-9 + conditioning) << i;
    if (omega > 1e-6 && omega < 3.1) {
      EXPECT_NEAR(s.dot(a.cross(b).normalized()), 0.0, 1e-9) << i;  // on the circle
    }
  }
}

TEST(DenseOutput, SlerpEndsAndDegenerateCasesAreDefined) {
  const Stokes a(0, 0, 1), b(1, 0, 0);
  EXPECT_EQ(slerp_sop(a, b, 0.0), a);
  EXPECT_EQ(slerp_sop(a, b, 1.0), b);
  EXPECT_NEAR((slerp_sop(a, b, 0.5) - Stokes(1, 0, 1).normalized()).norm(), 0.0, 1e-15);
  EXPECT_EQ(slerp_sop(a, a, 0.3), a);
  for (const Stokes& p : {Stokes(1, 0, 0), Stokes(0, 1, 0), Stokes(0, 0, 1), Stokes(1, 1, 1).normalized()}) {
    const Stokes half = slerp_sop(p, -p, 0.5);  // antipodal: a fixed perpendicular, halfway
    EXPECT_NEAR(half.norm(), 1.0, 1e-15);
    EXPECT_NEAR(half.dot(p), 0.0, 1e-15);
    EXPECT_EQ(slerp_sop(p, -p, 0.5), half) << "the same path every time";
  }
}

// A plant without a closed form moves along the great circle between its samples.
TEST(DenseOutput, ThePlantsDefaultIsTheGreatCircleBetweenSamples) {
  const TrialContext ctx = test::drift_context(5, 0, 100);
  auto drift = test::make_drift("random_walk", "{linewidth: 1.0e5}", ctx);
  Stokes before = ctx.start_sop;
  for (std::int64_t k = 1; k <= 100; ++k) {
    const Stokes now = drift->advance(k);
    for (const double f : {0.0, 0.25, 0.5, 1.0}) EXPECT_EQ(drift->within(f, before, now), slerp_sop(before, now, f));
    before = now;
  }
}

// The scrambler's SOP at a fraction j/N of period k is its SOP at period (k-1)N + j on
// a clock N times finer over the same duration (its phases are the same functions of
// time), for a steady rate and for a ramp.
TEST(DenseOutput, TheScramblersClosedFormIsItsOwnFinerClock) {
  constexpr int kN = 8;
  constexpr std::int64_t kPeriods = 500;
  for (const char* params : {"{rate: 3.0e5, precession: 0.02}", "{rate: 1.0e4, ramp_to: 2.0e6, precession: 0.1}"}) {
    auto coarse = test::make_drift("scrambler", params, test::drift_context(9, 2, kPeriods, 1e-6));
    auto fine = test::make_drift("scrambler", params, test::drift_context(9, 2, kPeriods * kN, 1e-6 / kN));
    Stokes before = Stokes(0, 0, 1);
    double worst = 0.0, chord_off = 0.0;  // the closed form's error; the great circle's
    for (std::int64_t k = 1; k <= kPeriods; ++k) {
      const Stokes now = coarse->advance(k);
      for (int j = 1; j <= kN; ++j) {
        const Stokes finer = fine->advance((k - 1) * kN + j);
        const double f = static_cast<double>(j) / kN;
        worst = std::max(worst, (coarse->within(f, before, now) - finer).norm());
        chord_off = std::max(chord_off, (slerp_sop(before, now, f) - finer).norm());
      }
      before = now;
    }
    EXPECT_LT(worst, 1e-9) << params;
    EXPECT_GT(chord_off, 1e-5) << params << ": the closed form is more than the great circle between samples";
  }
}

// The path at n + 1 instants (Drift::path, what the continuous-time metrics integrate)
// is within() at those instants: the great circle's recurrence for the default, the
// scrambler's rotors across their resynchronization every 4096 periods.
TEST(DenseOutput, APathIsWithinAtItsInstants) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 2000; ++i) {
    const Stokes a = random_sop(rng);
    Stokes b = i % 3 == 0 ? (-a + 1e-7 * random_sop(rng)).normalized() : random_sop(rng);
    if (i % 5 == 0) b = slerp_sop(a, b, 1e-8);
    std::vector<Stokes> nodes(9);
    geodesic_nodes(a, b, nodes);
    for (int j = 0; j <= 8; ++j) EXPECT_LT((nodes[j] - slerp_sop(a, b, j / 8.0)).norm(), 1e-12) << i << " " << j;
  }
  const TrialContext ctx = test::drift_context(9, 2, 9000);
  auto drift = test::make_drift("scrambler", "{rate: 1.0e4, ramp_to: 2.0e6, precession: 0.1}", ctx);
  Stokes before = ctx.start_sop;
  double worst = 0.0;
  for (std::int64_t k = 1; k <= 9000; ++k) {
    const Stokes now = drift->advance(k);
    std::vector<Stokes> nodes(k % 2 == 0 ? 9 : 65);
    ASSERT_TRUE(drift->path(before, now, nodes));
    const double n = static_cast<double>(nodes.size() - 1);
    for (std::size_t j = 0; j < nodes.size(); ++j)
      worst = std::max(worst, (nodes[j] - drift->within(static_cast<double>(j) / n, before, now)).norm());
    before = now;
  }
  // The rotors' own rounding between resynchronizations, as in the plant's samples.
  EXPECT_LT(worst, 1e-9);
}

// The birefringence plant's inner instants come from CVODE's own dense output: the
// same plant on a clock 8 times finer, whose control instants they are, within the
// integrator's tolerance; and its control instants are those of the plant never asked
// for a path.
TEST(DenseOutput, BirefringenceInnerInstantsAreCvodesDenseOutput) {
  constexpr int kN = 8;
  constexpr std::int64_t kPeriods = 300;
  const std::string params = "{rms_speed: 3.0e5, tau: 2.0e-5}";
  TrialContext with_path = test::drift_context(3, 1, kPeriods, 1e-6);
  with_path.hold_intervals = kN;
  auto coarse = test::make_drift("birefringence", params, with_path);
  auto plain = test::make_drift("birefringence", params, test::drift_context(3, 1, kPeriods, 1e-6));
  Stokes before = with_path.start_sop;
  std::vector<Stokes> nodes(kN + 1);
  double worst_inner = 0.0, worst_chord = 0.0;
  for (std::int64_t k = 1; k <= kPeriods; ++k) {
    const Stokes now = coarse->advance(k);
    EXPECT_EQ(now, plain->advance(k)) << "asking for the path moves no control instant";
    ASSERT_TRUE(coarse->path(before, now, nodes));
    for (int j = 1; j < kN; ++j) {
      worst_chord = std::max(worst_chord, (nodes[j] - slerp_sop(before, now, j / 8.0)).norm());
      worst_inner = std::max(worst_inner, std::abs(nodes[j].norm() - 1.0));
    }
    before = now;
  }
  EXPECT_LT(worst_inner, 1e-9) << "unit vectors";
  EXPECT_GT(worst_chord, 1e-7) << "more than the great circle between samples";
}

}  // namespace
}  // namespace poltrack
