#include "framework/engine/traces.hpp"

#include "framework/format/columns.hpp"
#include "framework/format/file_names.hpp"
#include "framework/format/trace_path.hpp"

#include <fmt/format.h>

#include <iterator>
#include <ostream>

namespace poltrack {
void write_trace_csv(std::ostream& out, const std::vector<TraceRow>& trace, double period_s, bool oracle) {
  const int stages = trace.empty() ? 0 : trace.front().applied.stages();
  out << columns::join(columns::trace::all(stages)) << '\n';
  // Row by row into the stream: a long trace is never held twice (rows and text).
  fmt::memory_buffer row;
  for (const TraceRow& r : trace) {
    row.clear();
    auto it = std::back_inserter(row);
    fmt::format_to(it, "{},{},{},{},{}", r.period, static_cast<double>(r.period) * period_s, r.s_in.x(), r.s_in.y(),
                   r.s_in.z());
    for (int k = 0; k < stages; ++k) fmt::format_to(it, ",{},{}", r.applied.va(k), r.applied.vc(k));
    for (const Stokes* s : {&r.s_out, &r.meas, &r.target}) fmt::format_to(it, ",{},{},{}", s->x(), s->y(), s->z());
    fmt::format_to(it, ",{},{},{},{},{},{}\n", r.chord, angle_from_chord(r.chord), r.hold_chord, r.hold_chord_max,
                   phase_name(r.phase), oracle ? 1 : 0);
    out.write(row.data(), static_cast<std::streamsize>(row.size()));
  }
}

std::string point_folder(const ExperimentConfig& cfg, std::int32_t point) {
  const SweepPoint& pt = cfg.point(point);
  std::vector<AxisText> axes;
  for (const AxisValue& a : pt.axes) {
    const auto info = cfg.axis_info.find(a.axis);
    axes.push_back({a.axis, a.value, info == cfg.axis_info.end() ? "" : info->second.unit});
  }
  return point_file_name(point, pt.variant, axes);
}

std::string trace_path(const ExperimentConfig& cfg, const TrialKey& key) {
  return trace_path(point_folder(cfg, key.point), cfg.strategy(key.point, key.strategy).label, key.trial);
}

}  // namespace poltrack
