// A test plugin for the MPI executor (tests/test_mpi.cpp): `fail_on_rank` holds its
// initial voltages, except on the MPI rank `rank` (Open MPI's OMPI_COMM_WORLD_RANK),
// where the trial after the first `after` that the process runs fails — `how: throw`
// as a strategy error, `how: kill` by SIGKILL, as a crashed rank does. `hold_on_rank_0`
// holds, and is registered on rank 0 (or without MPI) only: a configuration naming it
// cannot be read on the other ranks, as when a host sees other files.
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <string>

#include "framework/config/registry.hpp"
#include "framework/loop/strategy.hpp"

namespace poltrack {
namespace {

struct FailOptions {
  std::int64_t rank = 1;
  std::int64_t after = 0;
  std::string how = "throw";
};

std::atomic<std::int64_t> trials_here{0};

int this_rank() {
  const char* rank = std::getenv("OMPI_COMM_WORLD_RANK");
  return rank ? std::stoi(rank) : 0;
}

class FailOnRank final : public Strategy {
 public:
  explicit FailOnRank(const FailOptions& o) : opt_(o) {}
  void run(Port& port) override {
    if (this_rank() == opt_.rank && trials_here++ >= opt_.after) {
      if (opt_.how == "kill") std::raise(SIGKILL);
      throw StrategyError("fail_on_rank: the failure this test asked for");
    }
    const Voltages v = port.initial_voltages();
    while (!port.done()) port.measure(v, Phase::hold);
  }

 private:
  FailOptions opt_;
};

}  // namespace

void register_rank_failure(Registry& r) {
  Schema<FailOptions> s;
  s.integer("rank", &FailOptions::rank, "1", "the MPI rank whose trials fail", between(0, 1e6))
      .integer("after", &FailOptions::after, "1", "trials that rank runs before one fails", between(0, 1e9))
      .choice("how", &FailOptions::how, {"throw", "kill"}, "throw: a strategy error; kill: SIGKILL");
  r.strategies.add(
      make_plugin<Strategy>("fail_on_rank", "holds; fails on one MPI rank (a test plugin)", s,
                            [](const FailOptions& o, const TrialContext&) { return std::make_unique<FailOnRank>(o); }));
  if (this_rank() == 0)
    r.strategies.add(make_plugin<Strategy>("hold_on_rank_0", "holds; known on MPI rank 0 only (a test plugin)",
                                           Schema<FailOptions>{}, [](const FailOptions&, const TrialContext&) {
                                             return std::make_unique<FailOnRank>(FailOptions{-1, 0, "throw"});
                                           }));
}

}  // namespace poltrack
