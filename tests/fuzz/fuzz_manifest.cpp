// libFuzzer target: the manifest reader (parse_manifest, framework/format/manifest.hpp)
// as render uses it, through render's public entry render_results(): a results folder
// holding the fuzz input as manifest.json and nothing else, every figure kind switched
// off so that nothing is drawn or read besides the manifest. A malformed folder is a poltrack::Error
// (ResultsError, bad_input): expected. Anything else escaping is left uncaught (a crash).
//
// The folder is nested a few levels deep in this process's scratch folder so that the
// trace paths a manifest lists ("traces/../../trial_1.csv") can only reach empty
// folders of ours.
#include <cstddef>
#include <cstdint>

#include "framework/core/error.hpp"
#include "render/figures.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace poltrack::render;
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d = poltrack_fuzz::scratch_dir("manifest") / "a" / "b" / "c" / "results";
    std::filesystem::create_directories(d);
    return d;
  }();
  static const RenderOptions options = [] {
    RenderOptions o;
    o.out = dir / "figures";
    o.figures.sphere = o.figures.timeseries = o.figures.comparison = o.figures.ecdf = o.figures.animation =
        o.figures.speeds = false;
    o.nothing_is_error = false;
    return o;
  }();
  poltrack_fuzz::write_file(dir / "manifest.json", data, size);
  try {
    const RenderReport report = render_results(dir, options);
    (void)report;
  } catch (const poltrack::Error& e) {
    poltrack_fuzz::expected(e);
  }
  return 0;
}
