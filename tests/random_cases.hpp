// Random test cases that are the same on every compiler.
#pragma once

#include <random>

#include "framework/core/stokes.hpp"

namespace poltrack::test {

// A uniformly distributed SOP. The three draws are sequenced on purpose: as the
// arguments of one call their order is the compiler's choice (g++ evaluates them
// right to left, clang left to right), so a fixed seed gave each compiler other
// cases. The order is the one g++ used when the suite's counts were calibrated.
inline Stokes random_sop(std::mt19937_64& g) {
  std::normal_distribution<double> n;
  const double s3 = n(g), s2 = n(g), s1 = n(g);
  return Stokes(s1, s2, s3).normalized();
}

}  // namespace poltrack::test
