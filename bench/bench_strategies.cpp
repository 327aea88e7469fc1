// Compute time per loop period of each strategy against a zero-cost environment
// (bench/zero_cost_port.hpp), per phase where a strategy has phases. The loop
// budget of the paper's hardware is 1 us per period (ADC + polarimeter + DAC).
#include <benchmark/benchmark.h>

#include <chrono>

#include "app/registrations.hpp"
#include "zero_cost_port.hpp"

using namespace poltrack;

namespace {

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

void run_strategy(benchmark::State& state, const std::string& name, const std::string& params, bool near) {
  const YAML::Node n = YAML::Load(params);
  const Where w{"bench", "strategy"};
  const Built<Strategy> b = registry().strategies.find(name, w, n).build(entries_of(n, w), w, n.Mark());
  constexpr std::int64_t kPeriods = 100000;
  bench::ZeroCostPort port(kPeriods, near);
  std::int64_t periods = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    auto strategy = b.make(StrategyContext{1, RandomStream(StreamKey{1, 0, 0, Purpose::strategy})});
    port.reset();
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    strategy->run(port);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    periods += kPeriods;
  }
  state.SetItemsProcessed(periods);
  const double ns = 1e9 * seconds / static_cast<double>(periods);
  state.counters["ns_per_period"] = ns;
  state.counters["loop_budget_fraction"] = ns / 1000.0;  // of the 1 us loop
}

#define STRATEGY_BENCH(id, name, params, near)                                   \
  void BM_##id(benchmark::State& s) { run_strategy(s, name, params, near); } \
  BENCHMARK(BM_##id)->Unit(benchmark::kMicrosecond)

STRATEGY_BENCH(HybridRotation, "hybrid", "{}", false);                       // rotation step + state estimator
STRATEGY_BENCH(HybridSgdMeasured, "hybrid", "{}", true);                     // SGD with measured probes
STRATEGY_BENCH(HybridSgdOracle, "hybrid", "{gradient: oracle}", true);       // SGD on the true model
STRATEGY_BENCH(HybridSpsa, "hybrid", "{stabilizer: spsa}", true);
STRATEGY_BENCH(Sgd, "sgd", "{}", true);
STRATEGY_BENCH(Spsa, "spsa", "{}", true);
STRATEGY_BENCH(NloptCobyla, "nlopt", "{algorithm: LN_COBYLA}", true);    // per evaluation, restarts included
STRATEGY_BENCH(NloptBobyqa, "nlopt", "{algorithm: LN_BOBYQA}", true);
STRATEGY_BENCH(NloptNelderMead, "nlopt", "{algorithm: LN_NELDERMEAD}", true);
STRATEGY_BENCH(NloptSbplx, "nlopt", "{algorithm: LN_SBPLX}", true);
STRATEGY_BENCH(NloptPraxis, "nlopt", "{algorithm: LN_PRAXIS}", true);
STRATEGY_BENCH(Oracle, "oracle", "{}", true);
STRATEGY_BENCH(Hold, "hold", "{}", true);

}  // namespace

BENCHMARK_MAIN();
