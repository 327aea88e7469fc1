#include "framework/core/stop_signal.hpp"

#include <fmt/format.h>

namespace poltrack {
namespace {

extern "C" void on_stop_signal(int s) { detail::g_stop_signal.store(s, std::memory_order_relaxed); }

}  // namespace

std::string signal_name(int signal) {
  switch (signal) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    default:
      return fmt::format("signal {}", signal);
  }
}

int interrupted_exit_status(const std::exception& e) {
  const auto* i = dynamic_cast<const Interrupted*>(&e);
  return i ? 128 + i->signal() : 0;
}

void throw_if_stopped(const std::string& what) {
  if (const int s = stop_signal()) throw Interrupted(s, fmt::format("interrupted by {}: {}", signal_name(s), what));
}

StopSignals::StopSignals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sa.sa_flags = SA_RESETHAND;  // the second signal does what it always does
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &int_);
  sigaction(SIGTERM, &sa, &term_);
  sigaction(SIGHUP, &sa, &hup_);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &int_, nullptr);
  sigaction(SIGTERM, &term_, nullptr);
  sigaction(SIGHUP, &hup_, nullptr);
}

}  // namespace poltrack
