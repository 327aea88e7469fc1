// poltrack's error type. Every error the program reports is a poltrack::Error, and
// its category says whose move it is — and so how the program ends:
//
//   bad_input            what the user gave is wrong: a config or data file, a
//                        command-line value, a name, a results folder to render
//                        (exit status 2; the message names the file, line and key)
//   failed_precondition  the input is fine but the world is not as it must be: the
//                        folder holds another configuration's store, a tool is
//                        missing (exit status 2)
//   internal             a contract was broken or the machine failed: a plugin
//                        emitted a non-finite voltage, a write failed (exit status 1)
//
// exit_status() is the one mapping from category to exit status. Subclasses only
// say where an error comes from (InputError, StoreError, StrategyError, PlantError);
// they live next to the interface whose callers may throw them.
#pragma once

#include <exception>
#include <stdexcept>
#include <string>

namespace poltrack {

enum class ErrorCategory { bad_input, failed_precondition, internal };

class Error : public std::runtime_error {
 public:
  Error(ErrorCategory category, const std::string& what) : std::runtime_error(what), category_(category) {}
  ErrorCategory category() const noexcept { return category_; }

 private:
  ErrorCategory category_;
};

// 2 for bad input and failed preconditions, 1 for internal errors.
constexpr int exit_status(ErrorCategory c) { return c == ErrorCategory::internal ? 1 : 2; }

// A command a signal ended (core/stop_signal.hpp) exits with 128 + the signal, as a
// shell reports a process that signal killed.
class Interrupted;
int interrupted_exit_status(const std::exception& e);

// The exit status of any exception: an Error's category; anything else (bad_alloc,
// a library's own exception) is internal.
inline int exit_status(const std::exception& e) {
  if (const int s = interrupted_exit_status(e)) return s;
  const auto* err = dynamic_cast<const Error*>(&e);
  return exit_status(err ? err->category() : ErrorCategory::internal);
}

}  // namespace poltrack
