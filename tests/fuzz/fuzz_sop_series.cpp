// libFuzzer target: the reader of measured SOP series (plants/sop_series.hpp), plain
// CSV and PAX1000 exports alike, on arbitrary bytes written to a temporary file.
// Malformed input is reported as std::runtime_error (InputError, a poltrack::Error,
// derives from it): expected. Anything else escaping is left uncaught and so
// reported as a crash.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "plants/sop_series.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::filesystem::path file = poltrack_fuzz::scratch_dir("sop_series") / "series.csv";
  poltrack_fuzz::write_file(file, data, size);
  try {
    const poltrack::SopSeries s = poltrack::read_sop_series(file);
    (void)s;
  } catch (const std::runtime_error& e) {
    poltrack_fuzz::expected(e);
  }
  return 0;
}
