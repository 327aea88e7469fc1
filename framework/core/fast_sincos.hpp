// sin and cos of one argument together, without a library call: the inner loop of
// every device evaluation (rotation_from_vector) takes one per stage and period.
//
// Method: Cody-Waite reduction by pi/2 in three parts (q pi/2 exact for |x| < 2^20),
// then fdlibm's minimax polynomials for sin and cos on [-pi/4, pi/4], evaluated in
// plain multiplies and adds (no FMA, so every x86-64 computes the same bits), and the
// quadrant's signs and swap.
// Accuracy: absolute error at most kFastSincosMaxError = 2.5e-16 for |x| <= 2^20
// (tests/test_fast_sincos.cpp: 1.7e-16 measured against long double on 10^6 random
// points and the edge cases); beyond 2^20, and for non-finite x, it is std::sin and
// std::cos themselves.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace poltrack {

inline constexpr double kFastSincosMaxError = 2.5e-16;
inline constexpr double kFastSincosRange = 0x1p20;

inline void fast_sincos(double x, double& s, double& c) {
  if (!(std::abs(x) <= kFastSincosRange)) [[unlikely]] {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  // q = round(x 2/pi) by the 1.5 2^52 shift: its low bits are the quadrant.
  const double shifted = x * 0.63661977236758134308 + 0x1.8p52;
  const double q = shifted - 0x1.8p52;
  const auto quadrant = static_cast<std::uint32_t>(std::bit_cast<std::uint64_t>(shifted));
  // pi/2 = P1 + P2 + P3 (fdlibm pio2_1, pio2_2, pio2_2t); P1 and P2 have 33 bits, so
  // q P1 and q P2 are exact.
  double r = x - q * 1.57079632673412561417e+00;
  r -= q * 6.07710050630396597660e-11;
  r -= q * 2.02226624879595063154e-21;
  const double r2 = r * r;
  const double r4 = r2 * r2;
  // sin r = r + r^3 S(r^2), cos r = 1 - r^2/2 + r^4 C(r^2) (fdlibm __kernel_sin/__kernel_cos).
  const double sp = r + r * r2 *
                            ((-1.66666666666666324348e-01 + r2 * 8.33333333332248946124e-03) +
                             r4 * ((-1.98412698298579493134e-04 + r2 * 2.75573137070700676789e-06) +
                                   r4 * (-2.50507602534068634195e-08 + r2 * 1.58969099521155010221e-10)));
  const double cp =
      (1.0 - 0.5 * r2) + r4 * ((4.16666666666666019037e-02 + r2 * -1.38888888888741095749e-03) +
                               r4 * ((2.48015872894767294178e-05 + r2 * -2.75573143513906633035e-07) +
                                     r4 * (2.08757232129817482790e-09 + r2 * -1.13596475577881948265e-11)));
  const bool swap = quadrant & 1u;
  const double ss = swap ? cp : sp, cc = swap ? sp : cp;
  s = (quadrant & 2u) ? -ss : ss;
  c = ((quadrant + 1u) & 2u) ? -cc : cc;
}

}  // namespace poltrack
