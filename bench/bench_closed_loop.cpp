// Whole closed-loop periods: environment (targets, drift, true device, polarimeter,
// recorder) + strategy, in ns per period, against the hand-fused loop of the reference
// scenario (fused_reference_loop.hpp).
//
//   BM_ClosedLoop/<drift>/<strategy>  every registered drift plant (its defaults) x a set
//       of strategies, under the honest conditions of experiments/compare.yaml: switching
//       targets, one reference stage, 0.25 deg polarimeter noise, calibration error.
//   BM_Reference/framework            the reference scenario (experiments/paper.yaml,
//       reproduction: hybrid with oracle gradient, noise-free) in the framework.
//   BM_Reference/framework_no_holds   the same without the continuous-time metrics.
//   BM_ContinuousMetrics/...          a 100 krad/s scrambler tracked by `predictive`, with
//       and without the continuous-time metrics (every hold integrated on its path).
//   BM_Reference/fused                the fused loop with the Recorder's statistics;
//   BM_Reference/fused_bare           the fused loop keeping only the chord sum.
//   BM_ReferenceTrial/framework       whole trials through run_trial() (setup, 1000
//       periods, metrics, histograms: what the Monte Carlo engine pays per trial);
//   BM_ReferenceTrial/fused           the same with fused::run_trial().
//   BM_ReferenceRatio                 framework and fused interleaved on the same trials,
//       timed by thread CPU time, so load on a shared machine hits both alike: the
//       ratios framework / fused.
//   BM_ReferenceRatioHonest           the same for the honest variant (measured gradient,
//       every probe a period, 0.25 deg noise; paper.yaml's point 1).
//
// A steady-state benchmark runs one trial as long as the benchmark's iteration count
// (one iteration = one period), after a warm-up trial of the same key; its timed
// loop is exactly strategy->run(environment). allocs_per_period counts operator new in
// that loop (bench/alloc_counter.hpp); loop_budget is ns per period / 1000.
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <time.h>

#include "app/registrations.hpp"
#include "bench/alloc_counter.hpp"
#include "bench/fused_reference_loop.hpp"
#include "framework/config/config.hpp"
#include "framework/engine/runner.hpp"
#include "framework/engine/trial_factory.hpp"
#include "framework/loop/environment.hpp"

using namespace poltrack;

namespace {

constexpr std::int64_t kWarmupPeriods = 5000;
constexpr std::int64_t kTrialPeriods = 1000;  // the reference scenario's trial

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

// experiments/paper.yaml: point 0 the reproduction (hybrid with oracle gradient,
// noise-free), point 1 the honest variant (measured gradient, 0.25 deg noise).
const ExperimentConfig& paper() {
  static const ExperimentConfig cfg = [] {
    ExperimentConfig c = load_experiment(POLTRACK_SOURCE_DIR "/experiments/paper.yaml", registry());
    c.traces.clear();
    return c;
  }();
  return cfg;
}
const ExperimentConfig& reference() { return paper(); }

// The drift entry of plant `drift` at its defaults — but for a plant that has none for a
// required option: `replay` plays the shipped recording as bench_components.cpp does.
std::string drift_entry(const std::string& drift) {
  if (drift == "replay")
    return "{plant: replay, file: '" POLTRACK_SOURCE_DIR
           "/experiments/data/fiber_drift.csv', time_scale: 1.0e4, loop: true}";
  return fmt::format("{{plant: {}}}", drift);
}

// The pairs' scenario with drift plant `drift`.
ExperimentConfig pairs_config(const std::string& drift) {
  return parse_experiment(fmt::format(R"(experiment: bench
seed: 20160322
trials: 1
periods: 1000
scenario:
  start_sop: [0, 0, 1]
  drift: {}
  targets: {{plant: switching, every: 20, order: random}}
  device:
    stages: [{{v_pi: -10.5, v0: 9.5, va_bias: -0.5, vc_bias: 0.5}}]
  polarimeter: {{noise_deg: 0.25}}
  calibration: {{error_mean: -0.05, error_sd: 0.1}}
strategies:
  - {{strategy: hybrid, label: hybrid-oracle, gradient: oracle}}
  - {{strategy: hybrid, label: hybrid-measured}}
  - {{strategy: sgd}}
  - {{strategy: spsa}}
  - {{strategy: oracle}}
  - {{strategy: hold}}
  - {{strategy: nlopt, label: nlopt-sbplx, algorithm: LN_SBPLX}}
)",
                                      drift_entry(drift)),
                          "bench-pairs.yaml", registry());
}

// Trial `key` of cfg, `periods` long, from the framework's trial factory.
PreparedTrial make(const ExperimentConfig& cfg, const TrialKey& key, std::int64_t periods) {
  return make_trial(cfg, key, TrialOptions{false, periods});
}

// The framework's closed loop in steady state: one trial of max_iterations periods.
void closed_loop(benchmark::State& state, const ExperimentConfig& cfg, std::int32_t strategy) {
  const TrialKey key{0, strategy, 0};
  {
    PreparedTrial warm = make(cfg, key, kWarmupPeriods);
    warm.strategy->run(*warm.environment);
  }
  const std::int64_t periods = state.max_iterations;
  PreparedTrial trial = make(cfg, key, periods);
  SimEnvironment* env = trial.environment.get();
  Strategy* s = trial.strategy.get();
  const long long before = bench::allocations();
  while (state.KeepRunningBatch(periods)) s->run(*env);
  const long long allocs = bench::allocations() - before;
  if (env->period() != periods) state.SkipWithError("the strategy did not run the whole trial");
  bench::report_period(state, allocs, static_cast<double>(periods));
  state.counters["rotation_share"] = env->recorder().finish()[Metric::rotation_periods] / static_cast<double>(periods);
}

void BM_ReferenceFramework(benchmark::State& state) { closed_loop(state, reference(), 0); }

// The same without the continuous-time metrics (hold_intervals: 0), and the pair on a
// plant that moves within every period (a 100 krad/s scrambler, the predictive tracker),
// where each hold is integrated on its path.
ExperimentConfig without_holds(ExperimentConfig c) {
  c.hold_intervals = 0;
  return c;
}
void BM_ReferenceFrameworkNoHolds(benchmark::State& state) {
  static const ExperimentConfig cfg = without_holds(reference());
  closed_loop(state, cfg, 0);
}
const ExperimentConfig& moving() {
  static const ExperimentConfig cfg = parse_experiment(R"(experiment: bench
seed: 20160322
trials: 1
periods: 1000
scenario:
  drift: {plant: scrambler, rate: 1.0e5}
  targets: {plant: fixed}
  polarimeter: {noise_deg: 0.25}
strategies:
  - {strategy: predictive}
)",
                                                       "bench-moving.yaml", registry());
  return cfg;
}
void BM_MovingHolds(benchmark::State& state) { closed_loop(state, moving(), 0); }
void BM_MovingNoHolds(benchmark::State& state) {
  static const ExperimentConfig cfg = without_holds(moving());
  closed_loop(state, cfg, 0);
}

void fused_steady(benchmark::State& state, bool record) {
  const std::uint64_t seed = reference().seed;
  fused::ReferenceLoop(seed, 0, record).run(kWarmupPeriods);
  const std::int64_t periods = state.max_iterations;
  fused::ReferenceLoop loop(seed, 0, record);
  const long long before = bench::allocations();
  while (state.KeepRunningBatch(periods)) loop.run(periods);
  const long long allocs = bench::allocations() - before;
  benchmark::DoNotOptimize(loop.chord_sum());
  bench::report_period(state, allocs, static_cast<double>(periods));
  if (record)
    state.counters["rotation_share"] =
        static_cast<double>(loop.finish().rotation_periods) / static_cast<double>(periods);
}
void BM_ReferenceFused(benchmark::State& state) { fused_steady(state, true); }
void BM_ReferenceFusedBare(benchmark::State& state) { fused_steady(state, false); }

// Whole trials; one iteration is one period, so the time column is ns per period.
void BM_ReferenceTrialFramework(benchmark::State& state) {
  const ExperimentConfig& cfg = reference();
  run_trial(cfg, TrialKey{0, 0, 0});
  std::int64_t trials = 0;
  const long long before = bench::allocations();
  while (state.KeepRunningBatch(kTrialPeriods)) {
    const TrialResult r = run_trial(cfg, TrialKey{0, 0, trials++ % cfg.trials});
    benchmark::DoNotOptimize(r.metrics.values[0]);
  }
  const long long allocs = bench::allocations() - before;
  bench::report_period(state, allocs, static_cast<double>(trials * kTrialPeriods));
  state.counters["allocs_per_trial"] = static_cast<double>(allocs) / static_cast<double>(trials);
}

void BM_ReferenceTrialFused(benchmark::State& state) {
  const ExperimentConfig& cfg = reference();
  std::int64_t trials = 0;
  const long long before = bench::allocations();
  while (state.KeepRunningBatch(kTrialPeriods)) {
    const fused::Stats s = fused::run_trial(cfg.seed, static_cast<std::uint32_t>(trials++ % cfg.trials), kTrialPeriods);
    benchmark::DoNotOptimize(s.chord_mean);
  }
  const long long allocs = bench::allocations() - before;
  bench::report_period(state, allocs, static_cast<double>(trials * kTrialPeriods));
  state.counters["allocs_per_trial"] = static_cast<double>(allocs) / static_cast<double>(trials);
}

double thread_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Framework and fused loop interleaved, trial by trial, on the same trial keys, for
// paper.yaml's point `point` (0 reproduction, 1 honest). Steady: 10 000-period trials,
// only the loop timed (not the setup). Trial: ten 1000-period trials each, setup and
// reduction included.
void reference_ratio(benchmark::State& state, std::int32_t point) {
  const ExperimentConfig& cfg = paper();
  const fused::Variant variant = point == 0 ? fused::Variant::reproduction : fused::Variant::honest;
  constexpr std::int64_t kSteady = 10000;
  double fw = 0, fused_rec = 0, fused_bare = 0, fw_trial = 0, fused_trial = 0;
  std::int64_t i = 0, periods = 0;
  for (auto _ : state) {
    const TrialKey key{point, 0, i % cfg.trials};
    const auto seed = cfg.seed;
    const auto trial = static_cast<std::uint32_t>(key.trial);
    {
      PreparedTrial t = make(cfg, key, kSteady);
      const double t0 = thread_seconds();
      t.strategy->run(*t.environment);
      fw += thread_seconds() - t0;
    }
    for (bool record : {true, false}) {
      fused::ReferenceLoop loop(seed, trial, record, variant);
      const double t0 = thread_seconds();
      loop.run(kSteady);
      (record ? fused_rec : fused_bare) += thread_seconds() - t0;
      benchmark::DoNotOptimize(loop.chord_sum());
    }
    double t0 = thread_seconds();
    for (int j = 0; j < 10; ++j)
      benchmark::DoNotOptimize(run_trial(cfg, TrialKey{point, 0, (10 * i + j) % cfg.trials}).metrics.values[0]);
    fw_trial += thread_seconds() - t0;
    t0 = thread_seconds();
    for (int j = 0; j < 10; ++j)
      benchmark::DoNotOptimize(
          fused::run_trial(seed, static_cast<std::uint32_t>((10 * i + j) % cfg.trials), kTrialPeriods, variant)
              .chord_mean);
    fused_trial += thread_seconds() - t0;
    periods += kSteady;
    ++i;
  }
  const double p = static_cast<double>(periods);
  state.counters["framework_ns"] = 1e9 * fw / p;
  state.counters["fused_ns"] = 1e9 * fused_rec / p;
  state.counters["fused_bare_ns"] = 1e9 * fused_bare / p;
  state.counters["framework_trial_ns"] = 1e9 * fw_trial / p;
  state.counters["fused_trial_ns"] = 1e9 * fused_trial / p;
  state.counters["ratio"] = fw / fused_rec;                // framework / fused, with recording
  state.counters["ratio_bare"] = fw / fused_bare;          // framework / fused without recording
  state.counters["ratio_trial"] = fw_trial / fused_trial;  // whole trials, setup and reduction included
}
void BM_ReferenceRatio(benchmark::State& state) { reference_ratio(state, 0); }
void BM_ReferenceRatioHonest(benchmark::State& state) { reference_ratio(state, 1); }

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;

  // Every registered drift plant x the strategies of pairs_config(), by label.
  static std::vector<ExperimentConfig> configs;
  configs.reserve(registry().drifts.all().size());
  for (const auto& [drift, plugin] : registry().drifts.all()) {
    configs.push_back(pairs_config(drift));
    const ExperimentConfig& cfg = configs.back();
    const auto& strategies = cfg.points[0].strategies;
    for (std::size_t s = 0; s < strategies.size(); ++s)
      benchmark::RegisterBenchmark(
          fmt::format("BM_ClosedLoop/{}/{}", drift, strategies[s].label).c_str(),
          [&cfg, s](benchmark::State& st) { closed_loop(st, cfg, static_cast<std::int32_t>(s)); })
          ->Unit(benchmark::kNanosecond);
  }
  benchmark::RegisterBenchmark("BM_Reference/framework", BM_ReferenceFramework)->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("BM_Reference/framework_no_holds", BM_ReferenceFrameworkNoHolds)
      ->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("BM_ContinuousMetrics/scrambler_predictive", BM_MovingHolds)
      ->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("BM_ContinuousMetrics/scrambler_predictive_no_holds", BM_MovingNoHolds)
      ->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("BM_Reference/fused", BM_ReferenceFused)->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("BM_Reference/fused_bare", BM_ReferenceFusedBare)->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("BM_ReferenceTrial/framework", BM_ReferenceTrialFramework)->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("BM_ReferenceTrial/fused", BM_ReferenceTrialFused)->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("BM_ReferenceRatio", BM_ReferenceRatio)->Unit(benchmark::kMillisecond)->Iterations(10);
  benchmark::RegisterBenchmark("BM_ReferenceRatioHonest", BM_ReferenceRatioHonest)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(10);

  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
