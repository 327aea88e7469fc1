// fast_sincos (framework/core/fast_sincos.hpp) against long double sin and cos: within
// its stated maximum error on random arguments (fixed seeds) across its range and at
// the edges, and std::sin/std::cos themselves beyond it and for non-finite arguments.
// Device::apply_central gives bit for bit the numbers of apply().
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "framework/core/fast_sincos.hpp"
#include "framework/hardware/device.hpp"
#include "tests/random_cases.hpp"

using namespace poltrack;

namespace {

double error_of(double x) {
  double s, c;
  fast_sincos(x, s, c);
  const long double es = std::sin(static_cast<long double>(x)), ec = std::cos(static_cast<long double>(x));
  return static_cast<double>(std::max(std::abs(s - es), std::abs(c - ec)));
}

}  // namespace

TEST(FastSincos, WithinItsStatedErrorOnRandomArguments) {
  std::mt19937_64 g(15);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int i = 0; i < 1000000; ++i) {
    // Half uniform over +-50 rad (a stage's half retardation), half log-uniform up to 2^20.
    const double x = i % 2 ? 50.0 * u(g) : std::ldexp(u(g), static_cast<int>(g() % 71) - 50);
    worst = std::max(worst, error_of(x));
  }
  EXPECT_LE(worst, kFastSincosMaxError);
  EXPECT_GT(worst, 0.25 * kFastSincosMaxError) << "the stated error is far from the measured one";
}

TEST(FastSincos, EdgeCases) {
  const double pi = std::numbers::pi;
  for (double x : {0.0, -0.0, 1e-300, 5e-324, 1e-8, pi / 4, -pi / 4, pi / 2, pi, 3 * pi / 2, 2 * pi, 1e5 * pi,
                   kFastSincosRange, -kFastSincosRange, std::nextafter(kFastSincosRange, 0.0)})
    EXPECT_LE(error_of(x), kFastSincosMaxError) << x;
  double s, c;
  fast_sincos(0.0, s, c);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, 1.0);
  fast_sincos(1e-300, s, c);
  EXPECT_EQ(s, 1e-300);  // tiny arguments keep their full relative accuracy
  for (double x : {2.0 * kFastSincosRange, 1e300, -1e300}) {
    fast_sincos(x, s, c);
    EXPECT_EQ(s, std::sin(x)) << x;
    EXPECT_EQ(c, std::cos(x)) << x;
  }
  for (double x : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                   std::numeric_limits<double>::quiet_NaN()}) {
    fast_sincos(x, s, c);
    EXPECT_TRUE(std::isnan(s) && std::isnan(c)) << x;
  }
}

TEST(DeviceApplyCentral, TheNumbersOfApply) {
  std::mt19937_64 g(16);
  std::uniform_real_distribution<double> volts(-70.0, 70.0), param(0.5, 20.0), step(1e-3, 2.0);
  for (int stages = 1; stages <= kMaxStages; ++stages) {
    std::vector<StageParams> p;
    for (int k = 0; k < stages; ++k) p.push_back({-param(g), param(g), volts(g) / 70.0, volts(g) / 70.0});
    const Device d(p, 70.0);
    for (int trial = 0; trial < 200; ++trial) {
      Voltages x = Voltages::zeros(stages);
      // Some settings at the biases exactly: the zero-retardation series.
      for (int i = 0; i < 2 * stages; ++i)
        x[i] = trial % 7 == 0 ? (i % 2 ? p[i / 2].vc_bias : p[i / 2].va_bias) : volts(g);
      const double dd = trial % 5 == 0 ? 0.0 : step(g);
      const int n = 1 + trial % (2 * stages);
      const Stokes s_in = test::random_sop(g);
      std::array<Stokes, Device::kMaxSettings> out;
      d.apply_central(x, dd, n, s_in, out.data());
      for (int i = 0; i < n; ++i) {
        Voltages plus = x, minus = x;
        plus[i] = x[i] + dd;
        minus[i] = x[i] - dd;
        EXPECT_EQ(out[static_cast<std::size_t>(2 * i)], d.apply(plus, s_in)) << stages << " stages, +" << i;
        EXPECT_EQ(out[static_cast<std::size_t>(2 * i + 1)], d.apply(minus, s_in)) << stages << " stages, -" << i;
      }
    }
  }
}
