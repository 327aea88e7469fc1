#include "framework/config/reading/sweep_plan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "framework/config/config.hpp"
#include "framework/config/framework_schemas.hpp"
#include "framework/config/reading/strategies.hpp"
#include "framework/config/sweep.hpp"
#include "framework/config/tree_json.hpp"
#include "framework/config/units.hpp"
#include "framework/format/file_names.hpp"
#include "framework/loop/stage_properties.hpp"

namespace poltrack {

namespace {

// "variants[1].scenario.drift.speed" -> "drift.speed"; top-level keys keep their name.
std::string scenario_axis_name(const std::string& path) {
  const auto pos = path.rfind("scenario.");
  return pos == std::string::npos ? path : path.substr(pos + 9);
}

}  // namespace

void build_points(const std::string& variant, const std::string& description, const Entries& top, const Mark& top_mark,
                  const RawScenario& raw, const Mark& scen_mark, const Where& scen_where,
                  const std::vector<StrategySpec>& strategies, const Registry& reg, ExperimentConfig& cfg) {
  SweepContext sweep;
  const Where wt = Where{scen_where.file, ""}.with_sweep(&sweep);
  const Where ws = scen_where.with_sweep(&sweep);
  auto build = [&](SweepPoint& p) {
    ClockOptions clock;
    clock_schema().apply(top, wt, top_mark, clock, "the experiment", top_level_keys());
    p.clock.periods = clock.periods;
    p.clock.period_s = clock.period;
    const ConfigWarnings::PeriodScope period(clock.period);
    p.scenario = build_scenario(raw, scen_mark, ws, reg);
    if (p.scenario.polarimeter.window > 0.0 && cfg.hold_intervals == 0) {
      const Tree* given = raw.polarimeter.present ? find_entry(raw.polarimeter.entries, "window") : nullptr;
      ws.child("polarimeter")
          .child("window")
          .fail(given ? given->mark() : scen_mark,
                "an integrating polarimeter reads the output's path through the period: it needs hold_intervals > 0");
    }
  };
  SweepPoint first;
  build(first);
  // Counted before any point is built: a sweep too large is refused, not attempted.
  const std::size_t n = sweep.combinations();
  std::size_t cells = 0;
  for (const SweepPoint& p : cfg.points) cells += p.strategies.size();
  const auto count = [](std::size_t k) { return k == SIZE_MAX ? std::string("more than 2^64") : std::to_string(k); };
  const Mark at = sweep.axes().empty() ? top_mark : sweep.axes().front().mark;
  if (n > kMaxSweepPoints || cfg.points.size() + n > kMaxSweepPoints)
    Where{scen_where.file, ""}.fail(at, fmt::format("the sweeps make {} points{}: at most {} are supported", count(n),
                                                    cfg.points.empty() ? "" : " more", kMaxSweepPoints));
  if (n > (kMaxCells - cells) / std::max<std::size_t>(1, strategies.size()))
    Where{scen_where.file, ""}.fail(
        at, fmt::format("{} points x {} strategies{}: at most {} (point, strategy) pairs are supported", count(n),
                        strategies.size(), cells == 0 ? "" : fmt::format(" after {} more", cells), kMaxCells));
  for (std::size_t k = 0; k < n; ++k) {
    SweepPoint p;
    if (sweep.axes().empty()) {
      p = first;
    } else {
      const std::vector<std::size_t> c = sweep.combination(k);
      sweep.assign(c);
      build(p);
      for (std::size_t a = 0; a < c.size(); ++a) {
        const SweepAxis& ax = sweep.axes()[a];
        p.axes.push_back({scenario_axis_name(ax.path), ax.texts[c[a]], ""});
        cfg.axis_info[p.axes.back().axis] = {ax.unit, ax.scale};
      }
    }
    p.variant = variant;
    p.description = description;
    p.strategies = strategies;
    for (StrategySpec& st : p.strategies) resolve_driven_stages(st, static_cast<int>(p.scenario.device.stages.size()));
    for (StrategySpec& st : p.strategies)
      if (st.calibration_name != "none")
        for (PropertyInfo& i : calibration_error_properties(p.scenario.device.stages.size()))
          st.calibration.properties.push_back(std::move(i));
    for (const auto& av : p.axes)
      if (std::find(cfg.axis_names.begin(), cfg.axis_names.end(), av.axis) == cfg.axis_names.end())
        cfg.axis_names.push_back(av.axis);
    cfg.points.push_back(std::move(p));
  }
}

}  // namespace poltrack
