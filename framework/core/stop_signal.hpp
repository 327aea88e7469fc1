// Stopping on a signal. While a command holds a StopSignals, SIGINT, SIGTERM and SIGHUP
// do not kill the process: the first sets a flag that the loop, the engine, the exports,
// merge and render look at, so that the command ends with one message, a consistent
// store and no lock left behind (a second such signal kills at once, as usual). The
// flag is one relaxed atomic load: the control loop looks at it every few hundred periods.
#pragma once

#include <atomic>
#include <csignal>
#include <string>

#include "framework/core/error.hpp"

namespace poltrack {

namespace detail {
inline std::atomic<int> g_stop_signal{0};
}

// The signal that asked to stop, 0 if none.
inline int stop_signal() { return detail::g_stop_signal.load(std::memory_order_relaxed); }
// As a signal would (tests; the MPI executor, told by another rank).
inline void request_stop(int signal) { detail::g_stop_signal.store(signal, std::memory_order_relaxed); }

// "SIGINT", "SIGTERM", "SIGHUP", else "signal N".
std::string signal_name(int signal);

// A command ended by a signal; exit status 128 + the signal, as a shell reports a
// process the signal killed.
class Interrupted : public Error {
 public:
  Interrupted(int signal, const std::string& what) : Error(ErrorCategory::failed_precondition, what), signal_(signal) {}
  int signal() const noexcept { return signal_; }

 private:
  int signal_;
};

// Throws Interrupted ("interrupted by SIGINT: <what>") if a stop was asked for.
void throw_if_stopped(const std::string& what);

// Installs the handlers for its lifetime (the previous ones come back after).
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction int_ {
  }, term_{}, hup_{};
};

}  // namespace poltrack
