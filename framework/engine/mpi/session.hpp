// `poltrack run` across the ranks of an MPI job (`mpirun -np K`, `srun` under Slurm),
// built when CMake finds MPI (Open MPI from Debian). Rank 0 is the run as without MPI:
// it reads the configuration, holds the results folder and the store, writes traces and
// exports, decides the stopping rule from what is committed — and runs trials on its own
// threads too (rank_zero.hpp). Every other rank is a worker (worker.hpp): it reads the
// same configuration (the same files on every host), says hello (its identity, build,
// host and threads, or why it cannot run), then runs the chunks of trial keys rank 0
// sends and ships each chunk's results back (protocol.hpp), until rank 0 says stop.
//
// One thread of each rank talks to MPI while trials run — rank 0's talking thread, a
// worker's courier — and the main thread only before and after (MPI_THREAD_SERIALIZED).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "framework/config/config.hpp"

namespace poltrack {

// Whether this process was started by an MPI launcher (mpirun, srun): the variables
// Open MPI, PMIx or PMI set. Without one, `poltrack run` does not touch MPI at all.
bool mpi_launched();

// MPI_Init_thread .. MPI_Finalize, and rank 0's side of every worker's life.
class MpiSession {
 public:
  // What rank 0 knows of a worker from its hello.
  struct Peer {
    int threads = 1;
    std::string host;
  };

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

  // Rank 0: every worker's hello, once; throws the first worker's refusal of `cfg`.
  void greet(const ExperimentConfig& cfg);
  // Rank 0, after greet(): worker `rank` (1 .. ranks() - 1).
  const Peer& peer(int rank) const { return peers_.at(static_cast<std::size_t>(rank)); }

 private:
  void stop_workers();

  int rank_ = 0, ranks_ = 1;
  std::vector<Peer> peers_;  // by rank (rank 0's entry unused)
  bool greeted_ = false;
};

}  // namespace poltrack
