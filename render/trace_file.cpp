#include "trace_file.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "csv_table.hpp"

namespace poltrack::render {

TraceFile read_trace(const std::filesystem::path& path) {
  CsvReader in(path, "trace");
  const std::size_t c_period = in.column("period"), c_t = in.column("t_s"), c_chord = in.column("chord"),
                    c_phase = in.column("phase");
  const std::size_t c_in = in.column("s_in1"), c_out = in.column("s_out1"), c_meas = in.column("meas1"),
                    c_target = in.column("target1");
  const std::size_t c_oracle = in.find("oracle").value_or(in.header().size());
  for (std::size_t c : {c_in, c_out, c_meas, c_target})
    if (c + 2 >= in.header().size())
      throw std::runtime_error(fmt::format("{}:1: the trace has no column after '{}'", path.string(), in.header()[c]));
  TraceFile t;
  while (in.next()) {
    auto sop = [&](std::size_t c) { return Stokes(in.number(c), in.number(c + 1), in.number(c + 2)); };
    t.period.push_back(static_cast<std::int64_t>(in.number(c_period)));
    t.t_s.push_back(in.number(c_t));
    t.chord.push_back(in.number(c_chord));
    t.s_in.push_back(sop(c_in));
    t.s_out.push_back(sop(c_out));
    t.meas.push_back(sop(c_meas));
    t.target.push_back(sop(c_target));
    t.phase.push_back(in.cell(c_phase));
    if (c_oracle < in.header().size()) t.oracle = in.cell(c_oracle) == "1";
  }
  if (t.period.empty()) throw std::runtime_error(fmt::format("{}: the trace has no periods", path.string()));
  return t;
}

}  // namespace poltrack::render
