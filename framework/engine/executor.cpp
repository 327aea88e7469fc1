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

ExecutorInfo ThreadExecutor::describe() const {
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  return {"threads", 1, {threads_ > 0 ? threads_ : tbb::info::default_concurrency()}, {host}};
}

}  // namespace poltrack
