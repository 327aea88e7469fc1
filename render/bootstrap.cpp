#include "render/bootstrap.hpp"

#include <boost/math/distributions/normal.hpp>

#include <algorithm>
#include <utility>

namespace poltrack::render {

namespace {

std::uint64_t splitmix64(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Type-7 quantile of sorted values.
double quantile(const std::vector<double>& sorted, double q) {
  const double h = q * static_cast<double>(sorted.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(h));
  const std::size_t j = std::min(i + 1, sorted.size() - 1);
  return sorted[i] + (h - static_cast<double>(i)) * (sorted[j] - sorted[i]);
}

// The bias-corrected and accelerated (BCa) levels of the resampled means' quantiles
// (Efron 1987): the bias from the share of resampled means below the sample's, the
// acceleration from the jackknife's skewness. Plain percentiles undercover a skewed
// metric's mean (a 95% interval held an exponential mean in 90% of samples of 60).
std::pair<double, double> bca_levels(const std::vector<double>& x, const std::vector<double>& sorted_means,
                                     double level) {
  const boost::math::normal z;
  const double n = static_cast<double>(x.size());
  double sum = 0;
  for (double v : x) sum += v;
  const double mean = sum / n;
  const double below =
      static_cast<double>(std::lower_bound(sorted_means.begin(), sorted_means.end(), mean) - sorted_means.begin()) +
      0.5 * static_cast<double>(std::upper_bound(sorted_means.begin(), sorted_means.end(), mean) -
                                std::lower_bound(sorted_means.begin(), sorted_means.end(), mean));
  const double share = std::clamp(below / static_cast<double>(sorted_means.size()), 1e-6, 1.0 - 1e-6);
  const double z0 = boost::math::quantile(z, share);
  double num = 0, den = 0;
  for (double v : x) {
    const double d = (sum - v) / (n - 1) - mean;  // the jackknife mean without v, centred
    num += d * d * d;
    den += d * d;
  }
  const double a = den > 0 ? -num / (6.0 * std::pow(den, 1.5)) : 0.0;
  const auto adjusted = [&](double q) {
    const double zq = boost::math::quantile(z, q);
    const double w = z0 + (z0 + zq) / (1.0 - a * (z0 + zq));
    return std::isfinite(w) ? boost::math::cdf(z, w) : q;
  };
  const double tail = 0.5 * (1.0 - level);
  return {adjusted(tail), adjusted(1.0 - tail)};
}

}  // namespace

MeanInterval bootstrap_mean_interval(const std::vector<double>& values, std::uint64_t seed, double level,
                                     int resamples) {
  std::vector<double> x;
  for (double v : values)
    if (std::isfinite(v)) x.push_back(v);
  MeanInterval out;
  out.n = x.size();
  if (x.size() < kMinValuesForInterval || resamples < 2 || !(level > 0 && level < 1)) return out;
  const auto n = static_cast<std::uint64_t>(x.size());
  std::vector<double> means(static_cast<std::size_t>(resamples));
  std::uint64_t state = seed;
  for (double& m : means) {
    double sum = 0;
    for (std::uint64_t k = 0; k < n; ++k)
      sum += x[static_cast<std::size_t>(splitmix64(state) % n)];  // a bias below 2^-50 for any n here
    m = sum / static_cast<double>(n);
  }
  std::sort(means.begin(), means.end());
  const auto [a_lo, a_hi] = bca_levels(x, means, level);
  out.lo = quantile(means, a_lo);
  out.hi = quantile(means, a_hi);
  // The mean of values all alike is that value, not a rounding's neighbour.
  const auto [mn, mx] = std::minmax_element(x.begin(), x.end());
  out.lo = std::clamp(out.lo, *mn, *mx);
  out.hi = std::clamp(out.hi, *mn, *mx);
  return out;
}

}  // namespace poltrack::render
