#include "framework/stats/ert.hpp"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <array>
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

// Up to kColumns samples side by side per trial: one resampled index adds a
// contiguous block of 3 x columns doubles, which stay in registers.
constexpr std::size_t kColumns = 4;

// sums[k] += block(index)[k] for the resample's indices in order: each sum is added
// in the same order as one sample's own resampling would add it.
template <std::size_t C>
void add_resampled(const double* blocks, const std::uint32_t* index, std::size_t n, double* sums) {
  std::array<double, 3 * C> acc{};
  for (std::size_t i = 0; i < n; ++i) {
    const double* t = blocks + std::size_t{index[i]} * 3 * C;
    for (std::size_t k = 0; k < 3 * C; ++k) acc[k] += t[k];
  }
  std::copy(acc.begin(), acc.end(), sums);
}

using AddResampled = void (*)(const double*, const std::uint32_t*, std::size_t, double*);
constexpr std::array<AddResampled, kColumns + 1> kAddResampled = {nullptr, add_resampled<1>, add_resampled<2>,
                                                                  add_resampled<3>, add_resampled<4>};

// The percentile intervals of the samples `members` (each of n trials), every one
// resampled on the same indices from `rng` — for each sample exactly the sums, in the
// same order, that resampling it alone would give. Resample b reads the stream's
// draws b n .. (b + 1) n - 1, so resamples run in parallel (oneTBB, in the caller's
// arena) with the same bits for any thread count.
void bootstrap(const std::vector<ErtSample>& samples, const std::vector<std::size_t>& members, std::size_t n,
               const RandomStream& rng, int resamples, std::vector<ExpectedRunningTime>& out) {
  const std::size_t g = members.size();
  // Trial-major per group of columns: (events, recovered, spent) of up to kColumns samples.
  const std::size_t groups = (g + kColumns - 1) / kColumns;
  std::vector<std::vector<double>> blocks(groups);
  for (std::size_t c = 0; c < groups; ++c) {
    const std::size_t w = std::min(kColumns, g - c * kColumns);
    blocks[c].resize(n * 3 * w);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < w; ++j) {
        const RecoveryRuns& t = samples[members[c * kColumns + j]].kept()[i];
        double* b = &blocks[c][(i * w + j) * 3];
        b[0] = t.events;
        b[1] = t.recovered;
        b[2] = t.spent;
      }
  }
  std::vector<std::vector<double>> erts(g, std::vector<double>(static_cast<std::size_t>(resamples)));
  const auto n32 = static_cast<std::uint32_t>(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, static_cast<std::size_t>(resamples), 16),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      RandomStream r = rng;
                      r.discard(std::uint64_t{range.begin()} * n);
                      std::vector<std::uint32_t> index(n);
                      std::vector<double> sums(3 * g);
                      for (std::size_t b = range.begin(); b != range.end(); ++b) {
                        // Lemire's multiply-shift: the bias, below n / 2^32, is immaterial for n < 10^6.
                        for (std::uint32_t& i : index)
                          i = static_cast<std::uint32_t>((std::uint64_t{r.next_u32()} * n32) >> 32);
                        for (std::size_t c = 0; c < groups; ++c) {
                          const std::size_t w = std::min(kColumns, g - c * kColumns);
                          kAddResampled[w](blocks[c].data(), index.data(), n, &sums[c * kColumns * 3]);
                        }
                        // A resample of event-free trials has no ERT; it counts as no recovery (the pessimistic side).
                        for (std::size_t j = 0; j < g; ++j) {
                          const double* s = &sums[3 * j];
                          erts[j][b] = s[0] == 0.0 ? kInf : ratio(s[2], s[1], s[0]);
                        }
                      }
                    });
  for (std::size_t j = 0; j < g; ++j) {
    std::sort(erts[j].begin(), erts[j].end());
    out[members[j]].ci95_lo = percentile(erts[j], 0.025);
    out[members[j]].ci95_hi = percentile(erts[j], 0.975);
  }
}

}  // namespace

namespace {
bool finite(const RecoveryRuns& t) {
  return std::isfinite(t.events) && std::isfinite(t.recovered) && std::isfinite(t.spent);
}
}  // namespace

void ErtSample::add(const RecoveryRuns& t) {
  if (!finite(t)) return;
  ++n_;
  sum_.events += t.events;
  sum_.recovered += t.recovered;
  sum_.spent += t.spent;
  if (n_ <= kErtBootstrapTrials) {
    kept_.push_back(t);
  } else if (!kept_.empty()) {
    kept_.clear();
    kept_.shrink_to_fit();
  }
}

bool ErtSample::needs_residuals() const { return n_ > kErtBootstrapTrials && std::isfinite(totals().ert); }

void ErtSample::add_residual(const RecoveryRuns& t) {
  if (!finite(t)) return;
  const double u = t.spent - totals().ert * t.recovered;
  ss_ += u * u;
  ++residuals_;
}

ExpectedRunningTime ErtSample::totals() const {
  ExpectedRunningTime e;
  e.events = sum_.events;
  e.recovered = sum_.recovered;
  e.spent = sum_.spent;
  e.ert = ratio(e.spent, e.recovered, e.events);
  e.ci95_lo = e.ci95_hi = e.ert;
  return e;
}

ExpectedRunningTime ErtSample::with_delta_interval() const {
  ExpectedRunningTime out = totals();
  if (!std::isfinite(out.ert)) return out;
  if (residuals_ != n_) {
    out.ci95_lo = out.ci95_hi = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  const double n = static_cast<double>(n_);
  const double h = 1.96 * std::sqrt(ss_ / ((n - 1.0) * n)) / (out.recovered / n);
  out.ci95_lo = out.ert - h;
  out.ci95_hi = out.ert + h;
  return out;
}

ExpectedRunningTime expected_running_time(const std::vector<RecoveryRuns>& trials, RandomStream rng, int resamples) {
  return expected_running_times({trials}, rng, resamples).front();
}

std::vector<ExpectedRunningTime> expected_running_times(const std::vector<std::vector<RecoveryRuns>>& samples,
                                                        RandomStream rng, int resamples) {
  std::vector<ErtSample> added(samples.size());
  for (std::size_t j = 0; j < samples.size(); ++j) {
    for (const RecoveryRuns& t : samples[j]) added[j].add(t);
    if (added[j].needs_residuals())
      for (const RecoveryRuns& t : samples[j]) added[j].add_residual(t);
  }
  return expected_running_times(added, rng, resamples);
}

std::vector<ExpectedRunningTime> expected_running_times(const std::vector<ErtSample>& samples, RandomStream rng,
                                                        int resamples) {
  std::vector<ExpectedRunningTime> out(samples.size());
  // Samples to bootstrap, by size: one draw of the indices serves a whole group.
  std::map<std::size_t, std::vector<std::size_t>> groups;
  for (std::size_t j = 0; j < samples.size(); ++j) {
    ExpectedRunningTime& e = out[j];
    e = samples[j].totals();
    if (samples[j].size() == 0 || e.events == 0.0 || resamples < 1) continue;
    if (samples[j].size() > kErtBootstrapTrials)
      e = samples[j].with_delta_interval();
    else
      groups[samples[j].size()].push_back(j);
  }
  for (const auto& [n, members] : groups) bootstrap(samples, members, n, rng, resamples, out);
  return out;
}

}  // namespace poltrack
