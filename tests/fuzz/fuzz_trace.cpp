// libFuzzer target: the per-period trace reader (render/trace_file.hpp) on arbitrary
// bytes written to a temporary file. Malformed input is reported as
// std::runtime_error (or poltrack::Error, which derives from it): expected. Anything
// else escaping is left uncaught and so reported as a crash.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "render/trace_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::filesystem::path file = poltrack_fuzz::scratch_dir("trace") / "trial_0.csv";
  poltrack_fuzz::write_file(file, data, size);
  try {
    const poltrack::render::TraceFile t = poltrack::render::read_trace(file);
    (void)t;
  } catch (const std::runtime_error& e) {
    poltrack_fuzz::expected(e);
  }
  return 0;
}
