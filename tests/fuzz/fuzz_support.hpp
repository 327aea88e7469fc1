// Helpers of the fuzz targets. The fuzz input as a file: read_trace, CsvTable and render_results read paths. One
// file per process (the pid in its name), rewritten for every input, removed at exit.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <system_error>

namespace poltrack_fuzz {

// POLTRACK_FUZZ_VERBOSE=1 prints every expected error (to triage a corpus: e.g.
// `POLTRACK_FUZZ_VERBOSE=1 fuzz_config corpus/fuzz_config/*`).
inline void expected(const std::exception& e) {
  static const bool verbose = std::getenv("POLTRACK_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "expected error: %s\n", e.what());
}

// A fresh folder <tmp>/poltrack-fuzz-<name>-<pid>, removed at exit.
inline const std::filesystem::path& scratch_dir(const char* name) {
  static const std::filesystem::path dir = [name] {
    namespace fs = std::filesystem;
    const fs::path d =
        fs::temp_directory_path() / ("poltrack-fuzz-" + std::string(name) + "-" + std::to_string(getpid()));
    std::error_code ec;
    fs::remove_all(d, ec);
    fs::create_directories(d);
    static fs::path to_remove;
    to_remove = d;
    std::atexit([] {
      std::error_code e;
      std::filesystem::remove_all(to_remove, e);
    });
    return d;
  }();
  return dir;
}

// Writes data to path (truncating); aborts if it cannot, which is no finding of
// poltrack's but would make every result meaningless.
inline void write_file(const std::filesystem::path& path, const uint8_t* data, size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::perror(path.c_str());
    std::abort();
  }
}

}  // namespace poltrack_fuzz
