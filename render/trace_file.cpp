#include "trace_file.hpp"

#include <fmt/format.h>

#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace poltrack::render {

namespace {
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}
}  // namespace

TraceFile read_trace(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open the trace", path.string()));
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(fmt::format("{}:1: the trace is empty", path.string()));
  const std::vector<std::string> header = split(line);
  auto col = [&](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    throw std::runtime_error(fmt::format("{}:1: the trace has no column '{}'", path.string(), name));
  };
  const std::size_t c_period = col("period"), c_t = col("t_s"), c_chord = col("chord"), c_phase = col("phase");
  const std::size_t c_in = col("s_in1"), c_out = col("s_out1"), c_meas = col("meas1"), c_target = col("target1");
  std::size_t c_oracle = header.size();
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == "oracle") c_oracle = i;
  TraceFile t;
  std::size_t lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != header.size())
      throw std::runtime_error(fmt::format("{}:{}: {} fields, the header has {}", path.string(), lineno, cells.size(),
                                           header.size()));
    auto num = [&](std::size_t c) {
      double x;
      const std::string& s = cells[c];
      const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
      if (ec != std::errc() || p != s.data() + s.size())
        throw std::runtime_error(fmt::format("{}:{}: column '{}': '{}' is not a number", path.string(), lineno,
                                             header[c], s));
      return x;
    };
    auto sop = [&](std::size_t c) { return Stokes(num(c), num(c + 1), num(c + 2)); };
    t.period.push_back(static_cast<std::int64_t>(num(c_period)));
    t.t_s.push_back(num(c_t));
    t.chord.push_back(num(c_chord));
    t.s_in.push_back(sop(c_in));
    t.s_out.push_back(sop(c_out));
    t.meas.push_back(sop(c_meas));
    t.target.push_back(sop(c_target));
    t.phase.push_back(cells[c_phase]);
    if (c_oracle < cells.size()) t.oracle = cells[c_oracle] == "1";
  }
  if (t.period.empty()) throw std::runtime_error(fmt::format("{}: the trace has no periods", path.string()));
  return t;
}

}  // namespace poltrack::render
