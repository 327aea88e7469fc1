// Where the trials of a work list run: the seam between the engine, which decides
// what to run and stores what comes back (montecarlo.hpp), and what runs them.
// ThreadExecutor runs them on this process's oneTBB threads; MpiExecutor
// (mpi/rank_zero.hpp) across MPI ranks ships each result back to rank 0, which owns
// the store.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "framework/config/config.hpp"
#include "framework/engine/runner.hpp"

namespace poltrack {

// What the manifest records of the machinery: processes (MPI ranks), and per process
// in rank order its worker threads and host.
struct ExecutorInfo {
  std::string kind;  // "threads", "mpi" (or "merge", for poltrack merge)
  int processes = 1;
  std::vector<int> threads;
  std::vector<std::string> hosts;
};

class Executor {
 public:
  virtual ~Executor() = default;
  // Runs `keys`; `sink` receives each result, one at a time, in completion order, in
  // the calling process. `trace(key)`: keep that trial's per-period trace. A trial's
  // result depends only on its key, so any executor gives the same results.
  virtual void run(const ExperimentConfig& cfg, const std::vector<TrialKey>& keys,
                   const std::function<bool(const TrialKey&)>& trace,
                   const std::function<void(TrialResult&&)>& sink) = 0;
  virtual ExecutorInfo describe() const = 0;
};

// This machine's host name, and the threads a count of `threads` means (0: every core).
std::string host_name();
int resolved_threads(int threads);

// This process's oneTBB threads (0 = all cores): run_trials().
class ThreadExecutor final : public Executor {
 public:
  explicit ThreadExecutor(int threads) : threads_(threads) {}
  void run(const ExperimentConfig& cfg, const std::vector<TrialKey>& keys,
           const std::function<bool(const TrialKey&)>& trace, const std::function<void(TrialResult&&)>& sink) override;
  ExecutorInfo describe() const override;

 private:
  int threads_;
};

}  // namespace poltrack
