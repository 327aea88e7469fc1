#include "framework/stats/ert.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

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

// The percentile intervals of the samples `members` (each of n trials), every one
// resampled on the same indices from `rng` — for each sample exactly the sums, in the
// same order, that resampling it alone would give.
void bootstrap(const std::vector<std::vector<RecoveryRuns>>& kept, const std::vector<std::size_t>& members,
               std::size_t n, RandomStream rng, int resamples, std::vector<ExpectedRunningTime>& out) {
  const std::size_t g = members.size();
  // Trial-major: the g samples' values of one trial side by side.
  std::vector<RecoveryRuns> by_trial(n * g);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < g; ++j) by_trial[i * g + j] = kept[members[j]][i];
  std::vector<RecoveryRuns> sums(g);
  std::vector<std::vector<double>> erts(g, std::vector<double>(static_cast<std::size_t>(resamples)));
  const auto n32 = static_cast<std::uint32_t>(n);
  for (std::size_t b = 0; b < static_cast<std::size_t>(resamples); ++b) {
    std::fill(sums.begin(), sums.end(), RecoveryRuns{});
    for (std::uint32_t i = 0; i < n32; ++i) {
      // Lemire's multiply-shift: the bias, below n / 2^32, is immaterial for n < 10^6.
      const RecoveryRuns* t = &by_trial[static_cast<std::size_t>((std::uint64_t{rng.next_u32()} * n32) >> 32) * g];
      for (std::size_t j = 0; j < g; ++j) {
        sums[j].events += t[j].events;
        sums[j].recovered += t[j].recovered;
        sums[j].spent += t[j].spent;
      }
    }
    // A resample of event-free trials has no ERT; it counts as no recovery (the pessimistic side).
    for (std::size_t j = 0; j < g; ++j)
      erts[j][b] = sums[j].events == 0.0 ? kInf : ratio(sums[j].spent, sums[j].recovered, sums[j].events);
  }
  for (std::size_t j = 0; j < g; ++j) {
    std::sort(erts[j].begin(), erts[j].end());
    out[members[j]].ci95_lo = percentile(erts[j], 0.025);
    out[members[j]].ci95_hi = percentile(erts[j], 0.975);
  }
}

}  // namespace

ExpectedRunningTime expected_running_time(const std::vector<RecoveryRuns>& trials, RandomStream rng, int resamples) {
  return expected_running_times({trials}, rng, resamples).front();
}

std::vector<ExpectedRunningTime> expected_running_times(const std::vector<std::vector<RecoveryRuns>>& samples,
                                                        RandomStream rng, int resamples) {
  std::vector<ExpectedRunningTime> out(samples.size());
  std::vector<std::vector<RecoveryRuns>> kept(samples.size());
  // Samples to bootstrap, by size: one draw of the indices serves a whole group.
  std::map<std::size_t, std::vector<std::size_t>> groups;
  for (std::size_t j = 0; j < samples.size(); ++j) {
    for (const RecoveryRuns& t : samples[j])
      if (std::isfinite(t.events) && std::isfinite(t.recovered) && std::isfinite(t.spent)) kept[j].push_back(t);
    ExpectedRunningTime& e = out[j];
    for (const RecoveryRuns& t : kept[j]) {
      e.events += t.events;
      e.recovered += t.recovered;
      e.spent += t.spent;
    }
    e.ert = ratio(e.spent, e.recovered, e.events);
    if (kept[j].empty() || e.events == 0.0 || resamples < 1) {
      e.ci95_lo = e.ci95_hi = e.ert;
    } else if (kept[j].size() > kErtBootstrapTrials) {
      e = with_delta_interval(e, kept[j]);
    } else {
      groups[kept[j].size()].push_back(j);
    }
  }
  for (const auto& [n, members] : groups) bootstrap(kept, members, n, rng, resamples, out);
  return out;
}

}  // namespace poltrack
