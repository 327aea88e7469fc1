#include "plants/ou_spline.hpp"

#include <cmath>

namespace poltrack {
namespace {

// The six uniform quintic B-spline weights at u in [0, 1), for the samples
// j - 2 .. j + 3 of the interval [j h, (j + 1) h).
std::array<double, 6> weights(double u) {
  const double v = 1.0 - u, u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u;
  constexpr double k = 1.0 / 120.0;
  return {k * v * v * v * v * v,
          k * (26.0 - 50.0 * u + 20.0 * u2 + 20.0 * u3 - 20.0 * u4 + 5.0 * u5),
          k * (66.0 - 60.0 * u2 + 30.0 * u4 - 10.0 * u5),
          k * (26.0 + 50.0 * u + 20.0 * u2 - 20.0 * u3 - 20.0 * u4 + 10.0 * u5),
          k * (1.0 + 5.0 * u + 10.0 * u2 + 10.0 * u3 + 5.0 * u4 - 5.0 * u5),
          k * u5};
}

}  // namespace

double OuSpline::spline_variance(double r) {
  // The variance at u is a polynomial of degree 10 in u: 6-point Gauss-Legendre on
  // [0, 1] integrates it exactly.
  const double x[3] = {0.2386191860831969, 0.6612093864662645, 0.9324695142031521};
  const double w[3] = {0.4679139345726910, 0.3607615730481386, 0.1713244923791704};
  double v = 0.0;
  for (int q = 0; q < 6; ++q) {
    const double u = 0.5 + (q < 3 ? -0.5 : 0.5) * x[q % 3];
    const std::array<double, 6> b = weights(u);
    double at = 0.0;
    for (std::size_t i = 0; i < 6; ++i)
      for (std::size_t k = 0; k < 6; ++k)
        at += b[i] * b[k] * std::pow(r, std::abs(static_cast<int>(i) - static_cast<int>(k)));
    v += 0.5 * w[q % 3] * at;
  }
  return v;
}

OuSpline::OuSpline(double sigma, double tau, int per_tau, const RandomStream& rng)
    : h_(tau / per_tau), inv_h_(per_tau / tau), rng_(rng) {
  const double r = std::exp(-1.0 / per_tau);
  const double scaled = sigma / std::sqrt(spline_variance(r));
  keep_ = r;
  kick_ = scaled * std::sqrt(1.0 - r * r);
  // The first sample (j = -2) from the stationary law; the next ones by OU steps.
  Eigen::Vector3d& first = samples_[static_cast<std::size_t>(kWindow - 2)];
  for (int i = 0; i < 3; ++i) first[i] = scaled * rng_.normal();
  newest_ = -2;
}

void OuSpline::draw_next() {
  const Eigen::Vector3d& last = sample(newest_ + kWindow);  // newest_ >= -2: index stays non-negative
  Eigen::Vector3d next;
  for (int i = 0; i < 3; ++i) next[i] = keep_ * last[i] + kick_ * rng_.normal();
  ++newest_;
  samples_[static_cast<std::size_t>(newest_ + kWindow) % kWindow] = next;
}

bool OuSpline::rate(double t, Eigen::Vector3d& out) {
  if (!(t >= 0.0)) return false;
  const double x = t * inv_h_;
  const auto j = static_cast<std::int64_t>(x);  // the interval [j h, (j + 1) h)
  while (newest_ < j + 3) draw_next();
  if (j - 2 <= newest_ - kWindow) return false;
  const std::array<double, 6> b = weights(x - static_cast<double>(j));
  out.setZero();
  for (int i = 0; i < 6; ++i) out += b[static_cast<std::size_t>(i)] * sample(j - 2 + i + kWindow);
  return true;
}

}  // namespace poltrack
