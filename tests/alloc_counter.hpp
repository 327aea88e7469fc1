// The heap-allocation counter of the test binary: test_closed_loop.cpp replaces
// the global operator new (for the whole binary) and counts every call here, so
// tests can prove a control loop makes no allocation per period. It counts
// operator new only; C code calling malloc directly (e.g. NLopt's core) is not seen.
#pragma once

#include <atomic>

extern std::atomic<long long> g_allocations;
