// libFuzzer target: the experiment loader on arbitrary YAML text.
//
// Every poltrack::Error (bad_input and the other categories) is an expected outcome.
// Anything else escaping parse_experiment (a library's std::exception, bad_alloc) is
// deliberately left uncaught: std::terminate then aborts at the throw, so libFuzzer
// reports it as a crash with the throwing stack and the exception's what().
#include <cstddef>
#include <cstdint>
#include <string>

#include "app/registrations.hpp"
#include "framework/config/config.hpp"
#include "framework/core/error.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const poltrack::Registry registry = poltrack::make_registry();
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const poltrack::ExperimentConfig cfg = poltrack::parse_experiment(text, "fuzz.yaml", registry);
    (void)cfg;
  } catch (const poltrack::Error& e) {
    poltrack_fuzz::expected(e);
  }
  return 0;
}
