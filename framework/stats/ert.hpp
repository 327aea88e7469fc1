// COCO's expected running time (Hansen et al., the COCO platform's runtime measure),
// for recovery: events (target changes or transients) are the runs, a recovery to
// chord < threshold is a success, and every period an event spent — until its
// recovery, or to its window's end when it never recovered — counts as running time.
//   ERT = (periods spent over all events) / (events recovered)
// is the expected number of periods to one recovery if unsuccessful events were
// restarted; with every event recovered it is their mean recovery time. Its 95%
// interval is the percentile bootstrap over trials (resampled with replacement,
// `resamples` times, from a given random stream): trials are the independent units,
// and resampling them keeps the events of one trial together. The bootstrap costs
// resamples x trials draws, so beyond kErtBootstrapTrials trials — where the ratio of
// two means is as normal as its bootstrap shows — the interval is the delta method's,
// ERT +- 1.96 sd, sd^2 = sum (s_i - ERT r_i)^2 / ((n - 1) n rbar^2) for a trial's
// periods spent s_i and recoveries r_i.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "framework/core/random.hpp"

namespace poltrack {

// One trial's events, recoveries and periods spent.
struct RecoveryRuns {
  double events = 0.0, recovered = 0.0, spent = 0.0;
};

struct ExpectedRunningTime {
  double events = 0.0, recovered = 0.0, spent = 0.0;  // sums over trials
  double ert = 0.0;                                   // periods; +inf with no recovery, NaN with no event
  double ci95_lo = 0.0, ci95_hi = 0.0;                // percentile bootstrap; +inf when resamples lack a recovery
};

inline constexpr int kErtResamples = 2000;
inline constexpr std::size_t kErtBootstrapTrials = 10000;

// One sample's trials, added one at a time (trials with a non-finite count are left
// out). It keeps the trials for the bootstrap up to kErtBootstrapTrials; beyond, only
// their sums, so its memory stops growing with the trial count — and the delta
// method's sum of squares then comes from a second pass over the same trials in the
// same order (add_residual), the numbers a pass over kept trials would give.
class ErtSample {
 public:
  void add(const RecoveryRuns& t);
  std::size_t size() const { return n_; }
  const std::vector<RecoveryRuns>& kept() const { return kept_; }  // empty beyond kErtBootstrapTrials
  // Whether the interval needs the second pass: beyond kErtBootstrapTrials, with a finite ERT.
  bool needs_residuals() const;
  // The second pass: (s - ERT r)^2 of each trial added again, in the order of add().
  void add_residual(const RecoveryRuns& t);
  // The sums and the ERT, with the interval the delta method gives (ert.hpp's
  // formula); NaN bounds if the second pass did not see every trial.
  ExpectedRunningTime with_delta_interval() const;
  ExpectedRunningTime totals() const;

 private:
  std::size_t n_ = 0, residuals_ = 0;
  RecoveryRuns sum_;
  double ss_ = 0.0;  // sum of (s - ERT r)^2 over the second pass
  std::vector<RecoveryRuns> kept_;
};

// Trials with a non-finite count are left out. The stream is taken by value: every
// call with the same stream resamples the same trial indices (paired intervals).
ExpectedRunningTime expected_running_time(const std::vector<RecoveryRuns>& trials, RandomStream rng,
                                          int resamples = kErtResamples);
// Each sample's expected_running_time with this stream, bit for bit, computed together:
// samples of one size share one draw of the resampled indices (a point's every
// strategy, event and threshold), which is most of the bootstrap's cost. The
// resamples run in parallel on the calling oneTBB arena's threads, with the same
// bits for any thread count.
std::vector<ExpectedRunningTime> expected_running_times(const std::vector<std::vector<RecoveryRuns>>& samples,
                                                        RandomStream rng, int resamples = kErtResamples);
std::vector<ExpectedRunningTime> expected_running_times(const std::vector<ErtSample>& samples, RandomStream rng,
                                                        int resamples = kErtResamples);

}  // namespace poltrack
