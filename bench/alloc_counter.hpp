// Heap-allocation counting and the per-period counters of the benchmarks.
//
// Every bench binary links alloc_counter.cpp, which replaces the global operator
// new (plain, array, aligned; the nothrow forms forward to these) for the whole
// binary and counts each call, as tests/alloc_counter.hpp does for the tests. It
// counts operator new only: C code calling malloc directly (NLopt's core, SQLite)
// is not seen.
//
// report_period() puts the two counters every per-period benchmark reports:
//   allocs_per_period  operator-new calls in the timed loop / periods (0 in steady state)
//   loop_budget        share of the paper's 1 us loop one period used: ns per period / 1000,
//                      from the benchmark's own timer (CPU time unless UseRealTime)
// report_call() does the same for a component called within a period
// (allocs_per_call, loop_budget per call).
#pragma once

#include <benchmark/benchmark.h>

#include <atomic>

namespace poltrack::bench {

extern std::atomic<long long> g_allocations;

inline long long allocations() { return g_allocations.load(std::memory_order_relaxed); }

inline constexpr double kLoopPeriodS = 1e-6;  // the paper's hardware loop: ADC + polarimeter + DAC

// `allocs` counted over the timed loop, which ran `periods` periods.
inline void report_period(benchmark::State& state, long long allocs, double periods) {
  state.counters["allocs_per_period"] = benchmark::Counter(static_cast<double>(allocs) / periods);
  // kIsRate divides by the measured seconds and kInvert inverts: seconds / (periods * 1 us).
  state.counters["loop_budget"] =
      benchmark::Counter(periods * kLoopPeriodS, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

inline void report_call(benchmark::State& state, long long allocs, double calls) {
  state.counters["allocs_per_call"] = benchmark::Counter(static_cast<double>(allocs) / calls);
  state.counters["loop_budget"] =
      benchmark::Counter(calls * kLoopPeriodS, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace poltrack::bench
