#include "framework/engine/executor.hpp"

#include <oneapi/tbb/info.h>
#include <unistd.h>

#include "framework/engine/montecarlo.hpp"

namespace poltrack {

void ThreadExecutor::run(const ExperimentConfig& cfg, const std::vector<TrialKey>& keys,
                         const std::function<bool(const TrialKey&)>& trace,
                         const std::function<void(TrialResult&&)>& sink) {
  run_trials(cfg, keys, threads_, trace, sink);
}

std::string host_name() {
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  return host;
}

int resolved_threads(int threads) { return threads > 0 ? threads : tbb::info::default_concurrency(); }

ExecutorInfo ThreadExecutor::describe() const { return {"threads", 1, {resolved_threads(threads_)}, {host_name()}}; }

}  // namespace poltrack
