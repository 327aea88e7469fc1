#include "framework/engine/traces.hpp"

#include <fmt/format.h>

namespace poltrack {
namespace {

std::string num(double x) { return fmt::format("{}", x); }

}  // namespace

std::string trace_csv(const std::vector<TraceRow>& trace, double period_s, bool oracle) {
  std::string out = "period,t_s,s_in1,s_in2,s_in3";
  const int stages = trace.empty() ? 0 : trace.front().applied.stages();
  for (int k = 1; k <= stages; ++k) out += fmt::format(",va_{0},vc_{0}", k);
  out += ",s_out1,s_out2,s_out3,meas1,meas2,meas3,target1,target2,target3,chord,angle,phase,oracle\n";
  for (const TraceRow& r : trace) {
    out += fmt::format("{},{},{},{},{}", r.period, num(static_cast<double>(r.period) * period_s), num(r.s_in.x()),
                       num(r.s_in.y()), num(r.s_in.z()));
    for (int k = 0; k < stages; ++k) out += fmt::format(",{},{}", num(r.applied.va(k)), num(r.applied.vc(k)));
    for (const Stokes* s : {&r.s_out, &r.meas, &r.target})
      out += fmt::format(",{},{},{}", num(s->x()), num(s->y()), num(s->z()));
    out += fmt::format(",{},{},{},{}\n", num(r.chord), num(angle_from_chord(r.chord)), phase_name(r.phase),
                       oracle ? 1 : 0);
  }
  return out;
}

std::string trace_path(const ExperimentConfig& cfg, const TrialKey& key) {
  const SweepPoint& pt = cfg.points[static_cast<std::size_t>(key.point)];
  return fmt::format("traces/{}-{}/{}/trial_{}.csv", key.point, pt.variant,
                     pt.strategies[static_cast<std::size_t>(key.strategy)].label, key.trial);
}

}  // namespace poltrack
