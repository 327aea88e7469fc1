#include "framework/engine/mpi/session.hpp"

#include <mpi.h>

#include <cstdio>
#include <cstdlib>

#include "framework/core/stop_signal.hpp"
#include "framework/engine/mpi/transport.hpp"
#include "framework/engine/mpi/worker.hpp"
#include "framework/engine/revision.hpp"

namespace poltrack {
namespace {

using mpi::Hello;

// Why worker `rank`'s hello refuses the run of `cfg` ("" if it does not).
std::string refusal(int rank, const Hello& h, const ExperimentConfig& cfg) {
  if (h.revision != git_revision())
    return fmt::format(
        "rank {} (host {}) runs another poltrack build (revision {}; rank 0 runs {}): every rank must run the same "
        "build",
        rank, h.host, h.revision, git_revision());
  if (h.identity != cfg.identity && h.error.empty())
    return fmt::format(
        "rank {} (host {}) reads another configuration (identity {}; rank 0 reads {}): every host must see the same "
        "configuration and data files",
        rank, h.host, h.identity, cfg.identity);
  return "";
}

Hello read_hello(int rank) {
  const mpi::Message m = mpi::receive(rank);
  if (m.tag != mpi::kHello) throw Error(ErrorCategory::internal, fmt::format("rank {} spoke out of turn", rank));
  try {
    return mpi::from_bytes<Hello>(m.bytes);
  } catch (const std::exception&) {
    throw Error(ErrorCategory::failed_precondition,
                fmt::format("rank {} sent a hello this build cannot read: every rank must run the same build", rank));
  }
}

}  // namespace

bool mpi_launched() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

MpiSession::MpiSession(int& argc, char**& argv) {
  int provided = 0;
  if (MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS)
    throw Error(ErrorCategory::failed_precondition, "MPI could not be started (MPI_Init_thread failed)");
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks_);
  if (provided < MPI_THREAD_SERIALIZED) {
    // A worker's pipeline sends from its serial sink, on a oneTBB thread.
    if (rank_ == 0)
      std::fprintf(stderr, "poltrack: this MPI library does not allow calls from a thread other than main\n");
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  peers_.resize(static_cast<std::size_t>(ranks_));
}

MpiSession::~MpiSession() {
  if (stop_signal()) return;  // mpirun is ending the job: no handshake, no finalize to wait in
  if (rank_ == 0) {
    try {
      stop_workers();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "poltrack: stopping the worker ranks: %s\n", e.what());
    }
  }
  MPI_Finalize();
}

bool MpiSession::stopped_by_signal() const { return stop_signal() != 0; }

void MpiSession::greet(const ExperimentConfig& cfg) {
  if (greeted_) return;
  for (int w = 1; w < ranks_; ++w) {
    const Hello h = read_hello(w);
    peers_[static_cast<std::size_t>(w)] = {h.threads, h.host};
    if (const std::string why = refusal(w, h, cfg); !why.empty()) throw Error(ErrorCategory::failed_precondition, why);
    if (!h.error.empty()) throw mpi::Failure{h.error, h.category}.error(fmt::format("rank {} (host {})", w, h.host));
  }
  greeted_ = true;
}

void MpiSession::stop_workers() {
  for (int w = 1; w < ranks_; ++w) mpi::send(w, mpi::kStop, {});
  int left = ranks_ - 1;
  while (left > 0) {  // whatever a worker still sends (a hello, results) comes before its bye
    if (mpi::receive(MPI_ANY_SOURCE).tag == mpi::kBye) --left;
  }
}

int MpiSession::work(const std::function<ExperimentConfig()>& load, int threads) {
  return mpi::WorkerRank(threads).run(load);
}

}  // namespace poltrack
