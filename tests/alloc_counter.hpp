// The heap-allocation counter of the test binary: test_closed_loop.cpp replaces
// the global operator new (for the whole binary) and counts every call here, so
// tests can prove a control loop makes no allocation per period. It counts
// operator new only; C code calling malloc directly (e.g. NLopt's core) is not seen.
#pragma once

#include <atomic>
#include <string>

namespace poltrack {
struct ExperimentConfig;
}

extern std::atomic<long long> g_allocations;

// The reference scenario (paper_arcs drift, switching targets, 0.25 deg noise)
// with one strategy entry, `periods` long.
std::string alloc_reference_config(const std::string& strategy, int periods);
// Allocations made by trial 0 of cfg, after a warm-up run of it.
long long trial_allocations(const poltrack::ExperimentConfig& cfg);
