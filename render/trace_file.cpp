#include "render/trace_file.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "framework/format/columns.hpp"
#include "render/csv_table.hpp"

namespace poltrack::render {

TraceFile read_trace(const std::filesystem::path& path) {
  CsvReader in(path, "trace");
  namespace trace = columns::trace;
  const std::size_t c_period = in.column(trace::period), c_t = in.column(trace::t_s), c_chord = in.column(trace::chord),
                    c_phase = in.column(trace::phase);
  const std::size_t c_in = in.column(trace::sop(trace::s_in, 1)), c_out = in.column(trace::sop(trace::s_out, 1)),
                    c_meas = in.column(trace::sop(trace::meas, 1)), c_target = in.column(trace::sop(trace::target, 1));
  const std::size_t c_oracle = in.find(trace::oracle).value_or(in.header().size());
  for (std::size_t c : {c_in, c_out, c_meas, c_target})
    if (c + 2 >= in.header().size())
      throw std::runtime_error(fmt::format("{}:1: the trace has no column after '{}'", path.string(), in.header()[c]));
  TraceFile t;
  while (in.next()) {
    // What poltrack writes: unit SOPs (a reading at most unit length), chords in
    // [0, 2], increasing periods. Anything else is a damaged or foreign file, found
    // here before any figure is drawn.
    auto sop = [&](std::size_t c, bool unit) {
      const Stokes s(in.number(c), in.number(c + 1), in.number(c + 2));
      const double n = s.norm();
      if (!std::isfinite(n) || n > 1.0 + 1e-6 || (unit && n < 1.0 - 1e-6))
        in.fail(fmt::format("columns '{}'..: ({}, {}, {}) is not {} Stokes vector", in.header()[c], s.x(), s.y(), s.z(),
                            unit ? "a unit" : "a normalized"));
      return s;
    };
    const std::int64_t period = in.integer(c_period);
    if (period < 0 || (!t.period.empty() && period <= t.period.back()))
      in.fail(fmt::format("column 'period': {} does not follow period {}", period,
                          t.period.empty() ? std::string("-") : std::to_string(t.period.back())));
    t.period.push_back(period);
    t.t_s.push_back(in.number(c_t));
    if (!std::isfinite(t.t_s.back())) in.fail("column 't_s': not a finite time");
    t.chord.push_back(in.number(c_chord));
    if (!(t.chord.back() >= 0.0 && t.chord.back() <= 2.0 + 1e-9))
      in.fail(fmt::format("column 'chord': {} is not a chord in [0, 2]", t.chord.back()));
    t.s_in.push_back(sop(c_in, true));
    t.s_out.push_back(sop(c_out, true));
    t.meas.push_back(sop(c_meas, false));
    t.target.push_back(sop(c_target, true));
    t.phase.push_back(in.cell(c_phase));
    if (c_oracle < in.header().size()) t.oracle = in.cell(c_oracle) == "1";
  }
  if (t.period.empty()) throw std::runtime_error(fmt::format("{}: the trace has no periods", path.string()));
  return t;
}

}  // namespace poltrack::render
