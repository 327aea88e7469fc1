#include "framework/loop/window_mean.hpp"

#include <algorithm>

namespace poltrack {

namespace {

// The integrals from a panel's end back over d in [0, 2] sub-intervals of the quadratic
// Lagrange basis on its three nodes, the last node first: measured from the end, so a
// short window loses no digits to cancellation.
struct Weights {
  double last, middle, first;
};

Weights from_end(double d) {
  const double d2 = d * d;
  const double d3 = d2 * d;
  return {(d3 / 3.0 - 1.5 * d2 + 2.0 * d) / 2.0, -(d3 / 3.0 - d2), (d3 / 3.0 - d2 / 2.0) / 2.0};
}

}  // namespace

Stokes window_mean(std::span<const Stokes> nodes, double window) {
  const std::size_t n = nodes.size() - 1;
  const double span = window * static_cast<double>(n);  // sub-intervals back from the end
  Stokes sum = Stokes::Zero();
  for (std::size_t p = n; p >= 2; p -= 2) {  // panel [p - 2, p], its end n - p back
    const double d = std::min(span - static_cast<double>(n - p), 2.0);
    if (!(d > 0.0)) break;
    const Weights w = from_end(d);
    sum += w.last * nodes[p] + w.middle * nodes[p - 1] + w.first * nodes[p - 2];
  }
  return sum / span;
}

}  // namespace poltrack
