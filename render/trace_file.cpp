#include "render/trace_file.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "framework/format/columns.hpp"
#include "render/csv_table.hpp"

namespace poltrack::render {

namespace {

namespace trace = columns::trace;

// Where a trace's columns are; each SOP's three components follow its first.
struct TraceColumns {
  std::size_t period, t, chord, phase, s_in, s_out, meas, target, oracle;

  TraceColumns(const CsvReader& in, const std::filesystem::path& path)
      : period(in.column(trace::period)),
        t(in.column(trace::t_s)),
        chord(in.column(trace::chord)),
        phase(in.column(trace::phase)),
        s_in(in.column(trace::sop(trace::s_in, 1))),
        s_out(in.column(trace::sop(trace::s_out, 1))),
        meas(in.column(trace::sop(trace::meas, 1))),
        target(in.column(trace::sop(trace::target, 1))),
        oracle(in.find(trace::oracle).value_or(in.header().size())) {
    for (std::size_t c : {s_in, s_out, meas, target})
      if (c + 2 >= in.header().size())
        throw std::runtime_error(
            fmt::format("{}:1: the trace has no column after '{}'", path.string(), in.header()[c]));
  }
};

// An SOP's columns from `c`: a unit Stokes vector, or (a reading) at most unit length.
Stokes sop_at(const CsvReader& in, std::size_t c, bool unit) {
  const Stokes s(in.number(c), in.number(c + 1), in.number(c + 2));
  const double n = s.norm();
  if (!std::isfinite(n) || n > 1.0 + 1e-6 || (unit && n < 1.0 - 1e-6))
    in.fail(fmt::format("columns '{}'..: ({}, {}, {}) is not {} Stokes vector", in.header()[c], s.x(), s.y(), s.z(),
                        unit ? "a unit" : "a normalized"));
  return s;
}

// The row's period, time and chord: increasing periods, finite times, chords in [0, 2].
void read_clock_and_chord(const CsvReader& in, const TraceColumns& c, TraceFile& t) {
  const std::int64_t period = in.integer(c.period);
  if (period < 0 || (!t.period.empty() && period <= t.period.back()))
    in.fail(fmt::format("column 'period': {} does not follow period {}", period,
                        t.period.empty() ? std::string("-") : std::to_string(t.period.back())));
  t.period.push_back(period);
  t.t_s.push_back(in.number(c.t));
  if (!std::isfinite(t.t_s.back())) in.fail("column 't_s': not a finite time");
  t.chord.push_back(in.number(c.chord));
  if (!(t.chord.back() >= 0.0 && t.chord.back() <= 2.0 + 1e-9))
    in.fail(fmt::format("column 'chord': {} is not a chord in [0, 2]", t.chord.back()));
}

}  // namespace

// What poltrack writes is checked row by row: a damaged or foreign file is found here,
// before any figure is drawn.
TraceFile read_trace(const std::filesystem::path& path) {
  CsvReader in(path, "trace");
  const TraceColumns c(in, path);
  TraceFile t;
  while (in.next()) {
    read_clock_and_chord(in, c, t);
    t.s_in.push_back(sop_at(in, c.s_in, true));
    t.s_out.push_back(sop_at(in, c.s_out, true));
    t.meas.push_back(sop_at(in, c.meas, false));
    t.target.push_back(sop_at(in, c.target, true));
    t.phase.push_back(in.cell(c.phase));
    if (c.oracle < in.header().size()) t.oracle = in.cell(c.oracle) == "1";
  }
  if (t.period.empty()) throw std::runtime_error(fmt::format("{}: the trace has no periods", path.string()));
  return t;
}

}  // namespace poltrack::render
