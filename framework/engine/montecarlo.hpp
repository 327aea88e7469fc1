// The Monte Carlo engine: runs the trials an experiment asks for, in parallel
// (oneTBB), into the results store, skipping what the store already holds.
//
// run_trials() is the unit a distributed layer builds on: it takes any set of
// trial keys and hands each result to a sink; results are the same bit for bit
// for any thread count and any order of the keys. run_experiment() adds the
// store, traces, batches of the stopping rule and the progress bar.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <ostream>
#include <vector>

#include "framework/config/config.hpp"
#include "framework/engine/executor.hpp"
#include "framework/engine/runner.hpp"
#include "framework/engine/store.hpp"

namespace poltrack {

struct EngineOptions {
  int threads = 0;                 // worker threads; 0 = all cores
  bool progress = false;           // draw a progress bar
  double commit_interval_s = 0.1;  // finished trials are committed at least this often
  // ... and in batches of at most this many: a finished trial holds about 28 kB of
  // histograms until it is committed, so the batch bounds the run's memory whatever
  // the trials' speed (with the interval alone, 100 000 short trials hold 180 MB).
  std::size_t commit_batch = 256;
  Shard shard;  // only this shard's trials (a job array's task); the whole work list by default
};

// Trials run_trials holds at once on n threads: beyond a few per worker, room for what
// the others finish while the sink commits a batch (a commit of 256 trials takes as long
// as about 20 trials of the reference scenario), so no worker waits for it. Each holds
// a 28 kB result, and its trace if it is traced.
inline std::size_t trials_in_flight(int n) { return static_cast<std::size_t>(4 * n + 64); }

// Runs `keys` on `threads` threads (0 = all cores); `sink` receives each result
// on one thread at a time, in completion order. `trace(key)` says whether to
// keep the trial's per-period trace. Exceptions from trials propagate.
void run_trials(const ExperimentConfig& cfg, const std::vector<TrialKey>& keys, int threads,
                const std::function<bool(const TrialKey&)>& trace, const std::function<void(TrialResult&&)>& sink);

// The same with keys from `next` (called in turn, never at once; false: no more),
// so a pipeline can go on across a work list that arrives in pieces (an MPI rank's
// chunks) without waiting at each piece's end for its slowest trial. `next` may wait
// for keys, but returns false soon once `failing` is set: a trial or the sink has
// thrown, and run_trials rethrows that once the trials already running are done (their
// results are dropped).
using KeySource = std::function<bool(TrialKey& key, const std::atomic<bool>& failing)>;
void run_trials(const ExperimentConfig& cfg, const KeySource& next, int threads,
                const std::function<bool(const TrialKey&)>& trace, const std::function<void(TrialResult&&)>& sink);

// How the stopping rule ended at one sweep point.
struct StopOutcome {
  bool capped = false;                 // max_trials reached with a half-width still above the target
  double widest_half_width = 0;        // the largest 95% CI half-width of the rule's metric over strategies
  std::int32_t limiting_strategy = 0;  // the strategy with that half-width
};

struct RunReport {
  std::int64_t computed = 0;         // trials run now
  std::int64_t reused = 0;           // trials found in the store
  double seconds = 0.0;              // wall time
  std::vector<std::int64_t> trials;  // trials per strategy at each point, as decided
  std::vector<StopOutcome> stop;     // per point, when the configuration has a stopping rule
};

// The trials run on `executor`; without one, on a ThreadExecutor of opt.threads.
RunReport run_experiment(const ExperimentConfig& cfg, ResultStore& store, const std::filesystem::path& dir,
                         const EngineOptions& opt, Executor& executor, std::ostream& progress_out);
RunReport run_experiment(const ExperimentConfig& cfg, ResultStore& store, const std::filesystem::path& dir,
                         const EngineOptions& opt, std::ostream& progress_out);

}  // namespace poltrack
