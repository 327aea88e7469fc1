// Monte Carlo throughput on the reference scenario (experiments/paper.yaml,
// reproduction variant): simulated periods per second of wall time with 1 and 2
// worker threads, trials handed to a no-op sink (no store), and with the SQLite
// store in a temporary folder; and the export of a finished run's store.
#include <benchmark/benchmark.h>
#include <oneapi/tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include "app/registrations.hpp"
#include "bench/alloc_counter.hpp"
#include "framework/config/config.hpp"
#include "framework/engine/montecarlo.hpp"
#include "framework/engine/mpi/protocol.hpp"
#include "framework/engine/store.hpp"
#include "framework/report/output.hpp"

using namespace poltrack;

namespace {
const ExperimentConfig& reference() {
  static const ExperimentConfig cfg = [] {
    static const Registry reg = make_registry();
    ExperimentConfig c = load_experiment(POLTRACK_SOURCE_DIR "/experiments/paper.yaml", reg, Overrides{400, {}});
    c.traces.clear();
    c.points.resize(1);  // the reproduction: hybrid with oracle gradient
    return c;
  }();
  return cfg;
}

// Allocations per period and per trial (operator new only: SQLite's malloc is not seen).
// Trials allocate their setup and results; periods do not (bench_closed_loop.cpp).
void allocation_counters(benchmark::State& state, long long allocs, std::int64_t periods) {
  const double p = static_cast<double>(periods);
  state.counters["allocs_per_period"] = static_cast<double>(allocs) / p;
  state.counters["allocs_per_trial"] =
      static_cast<double>(allocs) / (p / static_cast<double>(reference().points[0].clock.periods));
}

// Every trial of point 0.
std::vector<TrialKey> point_keys(const ExperimentConfig& cfg) {
  std::vector<TrialKey> keys;
  for_each_trial(cfg, 0, 0, cfg.trials, Shard{}, [&](const TrialKey& k) { keys.push_back(k); });
  return keys;
}

void BM_MonteCarloThroughput(benchmark::State& state) {
  const ExperimentConfig& cfg = reference();
  const std::vector<TrialKey> keys = point_keys(cfg);
  const int threads = static_cast<int>(state.range(0));
  run_trials(
      cfg, std::vector<TrialKey>(keys.begin(), keys.begin() + 4), threads, [](const TrialKey&) { return false; },
      [](TrialResult&&) {});  // warm-up
  std::int64_t periods = 0;
  const long long before = bench::allocations();
  for (auto _ : state) {
    run_trials(
        cfg, keys, threads, [](const TrialKey&) { return false; },
        [&](TrialResult&& r) { benchmark::DoNotOptimize(r.metrics.values[0]); });
    periods += static_cast<std::int64_t>(keys.size()) * cfg.points[0].clock.periods;
  }
  allocation_counters(state, bench::allocations() - before, periods);
  state.counters["periods_per_s"] = benchmark::Counter(static_cast<double>(periods), benchmark::Counter::kIsRate);
  state.counters["threads"] = threads;
}
BENCHMARK(BM_MonteCarloThroughput)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

void BM_MonteCarloWithStore(benchmark::State& state) {
  const ExperimentConfig& cfg = reference();
  const int threads = static_cast<int>(state.range(0));
  const auto dir = std::filesystem::temp_directory_path() / ("poltrack-bench-" + std::to_string(::getpid()));
  std::int64_t periods = 0;
  const long long before = bench::allocations();
  for (auto _ : state) {
    state.PauseTiming();
    std::filesystem::remove_all(dir);
    ResultStore store(dir, cfg, false);
    EngineOptions opt;
    opt.threads = threads;
    state.ResumeTiming();
    run_experiment(cfg, store, dir, opt, std::cerr);
    periods += cfg.trials * cfg.points[0].clock.periods;
  }
  allocation_counters(state, bench::allocations() - before, periods);
  std::filesystem::remove_all(dir);
  state.counters["periods_per_s"] = benchmark::Counter(static_cast<double>(periods), benchmark::Counter::kIsRate);
  state.counters["threads"] = threads;
}
BENCHMARK(BM_MonteCarloWithStore)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

// The export of a finished run (report/output.hpp: trials.csv, summary, comparisons,
// recovery ECDFs, ERT with its bootstrap, manifest) from a store of N reference
// trials, on 1 or 2 threads: what a run costs after its last trial.
void BM_Export(benchmark::State& state) {
  const auto n = static_cast<std::int64_t>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  static const Registry reg = make_registry();
  ExperimentConfig cfg = load_experiment(POLTRACK_SOURCE_DIR "/experiments/paper.yaml", reg, Overrides{n, {}});
  cfg.traces.clear();
  cfg.points.resize(1);
  const auto dir = std::filesystem::temp_directory_path() / ("poltrack-bench-export-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  ResultStore store(dir, cfg, false);
  const RunReport report = run_experiment(cfg, store, dir, EngineOptions{}, std::cerr);
  RunInfo info;
  info.threads = threads;
  for (auto _ : state)
    tbb::task_arena(threads).execute([&] { benchmark::DoNotOptimize(export_results(dir, cfg, store, info, report)); });
  std::filesystem::remove_all(dir);
  state.counters["trials_per_s"] =
      benchmark::Counter(static_cast<double>(n * state.iterations()), benchmark::Counter::kIsRate);
  state.counters["threads"] = threads;
}
BENCHMARK(BM_Export)->Args({4000, 1})->Args({4000, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

namespace {

// What rank 0 of an MPI run does with each trial a worker ships (framework/engine/mpi/):
// the message read back (cereal, 32 results a message, as workers send them) and the
// trial committed to the store in batches of 256, as the engine's sink does. Its
// trials/s is the rate beyond which rank 0, not the workers, limits a run.
void BM_RankZeroIntake(benchmark::State& state) {
  const ExperimentConfig& cfg = reference();
  std::vector<TrialResult> results;
  run_trials(
      cfg, point_keys(cfg), 2, [](const TrialKey&) { return false; },
      [&](TrialResult&& r) { results.push_back(std::move(r)); });
  std::sort(results.begin(), results.end(), [](const auto& a, const auto& b) { return a.key < b.key; });
  std::vector<std::string> messages;
  std::size_t bytes = 0;
  for (std::size_t i = 0; i < results.size(); i += 32) {
    mpi::ResultBatch batch;
    batch.results.assign(results.begin() + static_cast<std::ptrdiff_t>(i),
                         results.begin() + static_cast<std::ptrdiff_t>(std::min(i + 32, results.size())));
    messages.push_back(mpi::to_bytes(batch));
    bytes += messages.back().size();
  }
  const auto dir = std::filesystem::temp_directory_path() / ("poltrack-bench-intake-" + std::to_string(::getpid()));
  for (auto _ : state) {
    state.PauseTiming();
    std::filesystem::remove_all(dir);
    ResultStore store(dir, cfg, false);
    std::vector<TrialResult> pending;
    state.ResumeTiming();
    for (const std::string& m : messages) {
      mpi::ResultBatch batch = mpi::from_bytes<mpi::ResultBatch>(m);
      for (TrialResult& r : batch.results) {
        pending.push_back(std::move(r));
        if (pending.size() == 256) {
          store.commit(pending);
          pending.clear();
        }
      }
    }
    store.commit(pending);
  }
  std::filesystem::remove_all(dir);
  state.counters["trials_per_s"] =
      benchmark::Counter(static_cast<double>(results.size() * state.iterations()), benchmark::Counter::kIsRate);
  state.counters["bytes_per_trial"] = static_cast<double>(bytes) / static_cast<double>(results.size());
}
BENCHMARK(BM_RankZeroIntake)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
