// `poltrack run` across the ranks of an MPI job (`mpirun -np K`, `srun` under Slurm),
// built when CMake finds MPI (Open MPI from Debian). Rank 0 is the run as without MPI:
// it reads the configuration, holds the results folder and the store, writes traces and
// exports, decides the stopping rule from what is committed — and runs trials on its own
// threads too. Every other rank is a worker: it reads the same configuration (the same
// files on every host), says hello (its identity, build, host and threads, or why it
// cannot run), then runs the chunks of trial keys rank 0 sends and ships each chunk's
// results back (cereal, app/trial_archive.hpp), until rank 0 says stop.
//
// Scheduling is dynamic: a rank gets its next chunk when it returns one, and chunks
// shrink as the work list runs out (a share of what remains, at most 64 trials a
// thread), so a slow rank holds back at most its last small chunk. A trial's result
// depends only on its key, so the store is the single process's bit for bit.
//
// One thread of each rank talks to MPI while trials run — rank 0's talking thread, a
// worker's courier — and the main thread only before and after (MPI_THREAD_SERIALIZED).
// Waiting ranks poll with short sleeps instead of Open MPI's busy wait, so an idle rank
// leaves its core to the ranks that compute.
#pragma once

#include <csignal>
#include <string>
#include <vector>

#include "framework/engine/executor.hpp"

namespace poltrack {

// Whether this process was started by an MPI launcher (mpirun, srun): the variables
// Open MPI, PMIx or PMI set. Without one, `poltrack run` does not touch MPI at all.
bool mpi_launched();

// MPI_Init_thread .. MPI_Finalize, and rank 0's side of every worker's life.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  // Rank 0: tells every worker to stop and takes their last messages first.
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  int rank() const { return rank_; }
  int ranks() const { return ranks_; }
  // Set when SIGTERM or SIGINT reached rank 0 (mpirun sends it when a rank fails or the
  // job is cancelled): the session then ends without the workers' handshake.
  bool stopped_by_signal() const;

  // A worker rank's whole life; `load` reads the configuration (and its plugins) and
  // throws what is wrong with it. Returns the process's exit status (0: rank 0 reports).
  int work(const std::function<ExperimentConfig()>& load, int threads);

 private:
  friend class MpiExecutor;
  struct Worker {
    int threads = 1;
    std::string host;
  };
  // Rank 0: every worker's hello; throws the first worker's refusal of `cfg`.
  void greet(const ExperimentConfig& cfg);
  void stop_workers();

  int rank_ = 0, ranks_ = 1;
  std::vector<Worker> workers_;  // by rank (rank 0's entry unused)
  bool greeted_ = false;
};

// Rank 0's executor: the work list in chunks among its own threads and the workers.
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
