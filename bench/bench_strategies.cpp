// Compute time per loop period of each strategy against a zero-cost environment
// (bench/zero_cost_port.hpp), per phase where a strategy has phases. One iteration is
// one period: the strategy runs one trial as long as the benchmark's iteration count,
// after a warm-up trial, so the time column is ns per period. allocs_per_period and
// loop_budget (share of the paper's 1 us hardware loop: ADC + polarimeter + DAC) as in
// bench/alloc_counter.hpp.
#include <benchmark/benchmark.h>

#include "alloc_counter.hpp"
#include "app/registrations.hpp"
#include "framework/config/yaml_tree.hpp"
#include "zero_cost_port.hpp"

using namespace poltrack;

namespace {

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

void run_strategy(benchmark::State& state, const std::string& name, const std::string& params, bool near) {
  const Built<Strategy> b = registry().strategies.build(name, parse_yaml(params, "bench"), Where{"bench", "strategy"});
  auto strategy = b.make(TrialContext{1, TrialClock{}, RandomStream(StreamKey{1, 0, 0, Purpose::strategy})});
  bench::ZeroCostPort warm(10000, near);
  strategy->run(warm);
  const std::int64_t periods = state.max_iterations;
  bench::ZeroCostPort port(periods, near);
  const long long before = bench::allocations();
  while (state.KeepRunningBatch(periods)) strategy->run(port);
  const long long allocs = bench::allocations() - before;
  bench::report_period(state, allocs, static_cast<double>(periods));
}

#define STRATEGY_BENCH(id, name, params, near)                               \
  void BM_##id(benchmark::State& s) { run_strategy(s, name, params, near); } \
  BENCHMARK(BM_##id)->Unit(benchmark::kNanosecond)

STRATEGY_BENCH(HybridRotation, "hybrid", "{}", false);                  // rotation step + state estimator
STRATEGY_BENCH(HybridSgdMeasured, "hybrid", "{}", true);                // SGD with measured probes
STRATEGY_BENCH(HybridSgdOracle, "hybrid", "{gradient: oracle}", true);  // SGD on the true model
STRATEGY_BENCH(HybridSpsa, "hybrid", "{stabilizer: spsa}", true);
STRATEGY_BENCH(Sgd, "sgd", "{}", true);
STRATEGY_BENCH(Spsa, "spsa", "{}", true);
STRATEGY_BENCH(NloptCobyla, "nlopt", "{algorithm: LN_COBYLA}", true);  // per evaluation, restarts included
STRATEGY_BENCH(NloptBobyqa, "nlopt", "{algorithm: LN_BOBYQA}", true);
STRATEGY_BENCH(NloptNelderMead, "nlopt", "{algorithm: LN_NELDERMEAD}", true);
STRATEGY_BENCH(NloptSbplx, "nlopt", "{algorithm: LN_SBPLX}", true);
STRATEGY_BENCH(NloptPraxis, "nlopt", "{algorithm: LN_PRAXIS}", true);
STRATEGY_BENCH(Oracle, "oracle", "{}", true);
// state estimate + Kalman predict and update + prediction + nearest equivalent setting
STRATEGY_BENCH(Predictive, "predictive", "{}", true);
STRATEGY_BENCH(PredictiveLatencyLag, "predictive", "{latency: 3, tau: 0.3e-6}", true);
STRATEGY_BENCH(Hold, "hold", "{}", true);

}  // namespace

BENCHMARK_MAIN();
