#include "framework/stats/wilcoxon.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace poltrack {

namespace {

// The ranks of |d|, doubled so that average ranks of ties stay integers; `tie_term`
// gets the sum of t^3 - t over the tie groups.
std::vector<std::size_t> doubled_ranks(const std::vector<double>& d, double& tie_term) {
  std::vector<std::size_t> order(d.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return std::abs(d[a]) < std::abs(d[b]); });
  std::vector<std::size_t> rank2(d.size());
  tie_term = 0.0;
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && std::abs(d[order[j + 1]]) == std::abs(d[order[i]])) ++j;
    for (std::size_t k = i; k <= j; ++k) rank2[order[k]] = i + 1 + j + 1;  // 2 * average of ranks i+1..j+1
    const double t = static_cast<double>(j - i + 1);
    tie_term += t * t * t - t;
    i = j + 1;
  }
  return rank2;
}

// Exact: the number of sign assignments giving each doubled sum, by dynamic programming.
double exact_p(const std::vector<std::size_t>& rank2, std::size_t total2, std::size_t w2) {
  std::vector<double> ways(total2 + 1, 0.0);
  ways[0] = 1.0;
  std::size_t reach = 0;
  for (std::size_t rk : rank2) {
    for (std::size_t s = reach + 1; s-- > 0;)
      if (ways[s] != 0.0) ways[s + rk] += ways[s];
    reach += rk;
  }
  const double all = std::pow(2.0, static_cast<double>(rank2.size()));
  double lower = 0.0, upper = 0.0;
  for (std::size_t s = 0; s <= total2; ++s) {
    if (s <= w2) lower += ways[s];
    if (s >= w2) upper += ways[s];
  }
  return std::min(1.0, 2.0 * std::min(lower, upper) / all);
}

}  // namespace

SignedRankResult wilcoxon_signed_rank(const std::vector<double>& differences) {
  std::vector<double> d;
  for (double x : differences)
    if (std::isfinite(x) && x != 0.0) d.push_back(x);
  SignedRankResult r;
  r.n = d.size();
  if (d.empty()) return r;

  double tie_term = 0.0;
  const std::vector<std::size_t> rank2 = doubled_ranks(d, tie_term);
  std::size_t w2 = 0, total2 = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    total2 += rank2[i];
    if (d[i] > 0) w2 += rank2[i];
  }
  r.w_plus = static_cast<double>(w2) / 2.0;
  if (d.size() <= 50) {
    r.p = exact_p(rank2, total2, w2);
    r.exact = true;
    return r;
  }
  const double n = static_cast<double>(d.size());
  const double mean = n * (n + 1) / 4.0;
  const double var = n * (n + 1) * (2 * n + 1) / 24.0 - tie_term / 48.0;
  if (!(var > 0)) return r;
  const double dev = std::abs(r.w_plus - mean) - 0.5;
  const double z = std::max(dev, 0.0) / std::sqrt(var);
  r.p = std::min(1.0, std::erfc(z / std::sqrt(2.0)));
  return r;
}

}  // namespace poltrack
