// Reads a per-period trace CSV written by `poltrack run` (traces/...). Columns are
// found by name, so traces of any number of stages read the same way.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "framework/core/stokes.hpp"

namespace poltrack::render {

struct TraceFile {
  std::vector<std::int64_t> period;
  std::vector<double> t_s, chord;
  std::vector<Stokes> s_in, s_out, meas, target;
  std::vector<std::string> phase;
  bool oracle = false;
};

// Throws std::runtime_error "file:line: what is wrong" for a missing file, a
// missing column or a malformed number.
TraceFile read_trace(const std::filesystem::path& path);

}  // namespace poltrack::render
