// libFuzzer target: render's CSV readers (render/csv_table.hpp) on arbitrary bytes
// written to a temporary file: CsvTable::read and the streaming CsvReader, with
// number() and integer() on every cell, plus the free helpers. Their errors are
// std::runtime_error: expected. Anything else escaping is left uncaught (a crash).
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "render/csv_table.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

template <class F>
void expect_runtime_error(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    poltrack_fuzz::expected(e);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace poltrack::render;
  static const std::filesystem::path file = poltrack_fuzz::scratch_dir("csv") / "summary.csv";
  poltrack_fuzz::write_file(file, data, size);

  // The in-memory table (summary.csv, recovery.csv).
  expect_runtime_error([&] {
    const CsvTable t = CsvTable::read(file, "summary");
    for (const std::string& name : t.header()) {
      (void)t.find(name);
      (void)t.column(name);
    }
    expect_runtime_error([&] { (void)t.column("strategy"); });
    for (std::size_t r = 0; r < t.rows(); ++r) {
      (void)t.line(r);
      for (std::size_t c = 0; c < t.header().size(); ++c) {
        (void)t.cell(r, c);
        expect_runtime_error([&] { (void)t.number(r, c); });
        expect_runtime_error([&] { (void)t.integer(r, c); });
      }
    }
  });

  // The streaming reader (traces).
  expect_runtime_error([&] {
    CsvReader in(file, "trace");
    expect_runtime_error([&] { (void)in.column("period"); });
    while (in.next()) {
      (void)in.line();
      for (std::size_t c = 0; c < in.cells().size(); ++c) {
        (void)in.cell(c);
        expect_runtime_error([&] { (void)in.number(c); });
        expect_runtime_error([&] { (void)in.integer(c); });
      }
    }
  });

  // The free helpers on the whole input as one line.
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (const std::string& cell : split_csv_line(text)) {
    (void)parse_number(cell);
    (void)parse_integer(cell);
  }
  return 0;
}
