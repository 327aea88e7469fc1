// Rank 0's executor: the work list in chunks among its own threads and the workers.
//
// Scheduling is dynamic: a rank gets its next chunk when it returns one, and chunks
// shrink as the work list runs out (a share of what remains, at most 64 trials a
// thread), so a slow rank holds back at most its last small chunk. A trial's result
// depends only on its key, so the store is the single process's bit for bit.
#pragma once

#include "framework/engine/executor.hpp"
#include "framework/engine/mpi/session.hpp"

namespace poltrack {

class MpiExecutor final : public Executor {
 public:
  // Waits for every worker's hello; throws Error naming the rank if one cannot run cfg.
  MpiExecutor(MpiSession& session, const ExperimentConfig& cfg, int threads);
  void run(const ExperimentConfig& cfg, const std::vector<TrialKey>& keys,
           const std::function<bool(const TrialKey&)>& trace, const std::function<void(TrialResult&&)>& sink) override;
  ExecutorInfo describe() const override;

 private:
  MpiSession& session_;
  int threads_;
};

}  // namespace poltrack
