#include "framework/stats/ert.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace poltrack {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double ratio(double spent, double recovered, double events) {
  if (events == 0.0) return std::numeric_limits<double>::quiet_NaN();
  return recovered > 0.0 ? spent / recovered : kInf;
}

// The order statistic at fraction q of sorted values (the nearest rank, as COCO's bootstrap).
double percentile(const std::vector<double>& sorted, double q) {
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size()))) - 1;
  return sorted[std::min(i, sorted.size() - 1)];
}

// The delta method's interval for a ratio of means (ert.hpp); the ERT itself is unchanged.
ExpectedRunningTime with_delta_interval(ExpectedRunningTime out, const std::vector<RecoveryRuns>& kept) {
  if (!std::isfinite(out.ert)) {
    out.ci95_lo = out.ci95_hi = out.ert;
    return out;
  }
  const auto n = static_cast<double>(kept.size());
  const double rbar = out.recovered / n;
  double ss = 0.0;
  for (const RecoveryRuns& t : kept) {
    const double u = t.spent - out.ert * t.recovered;
    ss += u * u;
  }
  const double h = 1.96 * std::sqrt(ss / ((n - 1.0) * n)) / rbar;
  out.ci95_lo = out.ert - h;
  out.ci95_hi = out.ert + h;
  return out;
}

}  // namespace

ExpectedRunningTime expected_running_time(const std::vector<RecoveryRuns>& trials, RandomStream rng, int resamples) {
  std::vector<RecoveryRuns> kept;
  kept.reserve(trials.size());
  for (const RecoveryRuns& t : trials)
    if (std::isfinite(t.events) && std::isfinite(t.recovered) && std::isfinite(t.spent)) kept.push_back(t);
  ExpectedRunningTime out;
  for (const RecoveryRuns& t : kept) {
    out.events += t.events;
    out.recovered += t.recovered;
    out.spent += t.spent;
  }
  out.ert = ratio(out.spent, out.recovered, out.events);
  if (kept.empty() || out.events == 0.0 || resamples < 1) {
    out.ci95_lo = out.ci95_hi = out.ert;
    return out;
  }
  if (kept.size() > kErtBootstrapTrials) return with_delta_interval(out, kept);
  std::vector<double> erts(static_cast<std::size_t>(resamples));
  const auto n = static_cast<std::uint32_t>(kept.size());
  for (double& e : erts) {
    double events = 0.0, recovered = 0.0, spent = 0.0;
    for (std::uint32_t i = 0; i < n; ++i) {
      // Lemire's multiply-shift: the bias, below n / 2^32, is immaterial for n < 10^6.
      const RecoveryRuns& t = kept[static_cast<std::size_t>((std::uint64_t{rng.next_u32()} * n) >> 32)];
      events += t.events;
      recovered += t.recovered;
      spent += t.spent;
    }
    // A resample of event-free trials has no ERT; it counts as no recovery (the pessimistic side).
    e = events == 0.0 ? kInf : ratio(spent, recovered, events);
  }
  std::sort(erts.begin(), erts.end());
  out.ci95_lo = percentile(erts, 0.025);
  out.ci95_hi = percentile(erts, 0.975);
  return out;
}

}  // namespace poltrack
