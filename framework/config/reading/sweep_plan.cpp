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

// The raw scenario with one point's values in place of its sweeps.
RawScenario assigned(const RawScenario& r, const std::vector<SweepAssignment>& values) {
  RawScenario out = r;
  if (r.start_sop) out.start_sop = assigned(*r.start_sop, values);
  for (Section* s : {&out.drift, &out.targets, &out.device, &out.polarimeter, &out.calibration})
    s->entries = assigned(s->entries, values);
  return out;
}

// The top-level keys a point reads (top_schema checked the others).
Entries clock_entries_of(const Entries& top) {
  Entries out;
  const std::vector<std::string> clock_keys = clock_schema().names();
  for (const Entry& e : top)
    if (std::find(clock_keys.begin(), clock_keys.end(), e.first.text()) != clock_keys.end()) out.push_back(e);
  return out;
}

class PointPlan {
 public:
  PointPlan(const VariantInput& v, const Registry& reg, ExperimentConfig& cfg)
      : v_(v), reg_(reg), cfg_(cfg), clock_(clock_entries_of(*v.top)), top_where_{v.scenario_where.file, ""} {}

  void run() {
    SweepPoint first;
    std::vector<SweepAxis> axes;
    {
      const SweepDiscovery sweep;
      build(clock_, v_.scenario, first);
      axes = sweep.axes();
    }
    const std::size_t n = combinations(axes);
    check_count(n, axes.empty() ? v_.top_mark : axes.front().mark);
    for (std::size_t k = 0; k < n; ++k) {
      if (axes.empty()) {
        add(first);
        continue;
      }
      SweepPoint p;
      const std::vector<std::size_t> c = combination(axes, k);
      const std::vector<SweepAssignment> values = assignments(axes, c);
      build(assigned(clock_, values), assigned(v_.scenario, values), p);
      for (std::size_t a = 0; a < c.size(); ++a) {
        const SweepAxis& ax = axes[a];
        p.axes.push_back({scenario_axis_name(ax.path), ax.texts[c[a]], ""});
        cfg_.axis_info[p.axes.back().axis] = {ax.unit, ax.scale};
      }
      add(std::move(p));
    }
  }

 private:
  // One point's clock and scenario, from trees that hold its values.
  void build(const Entries& clock_entries, const RawScenario& scenario, SweepPoint& p) const {
    ClockOptions clock;
    clock_schema().apply(clock_entries, top_where_, v_.top_mark, clock, "the experiment", top_level_keys());
    p.clock.periods = clock.periods;
    p.clock.period_s = clock.period;
    const ConfigWarnings::PeriodScope period(clock.period);
    p.scenario = build_scenario(scenario, v_.scenario_mark, v_.scenario_where, reg_);
    if (p.scenario.polarimeter.window > 0.0 && cfg_.hold_intervals == 0) {
      const Tree* given = scenario.polarimeter.present ? find_entry(scenario.polarimeter.entries, "window") : nullptr;
      v_.scenario_where.child("polarimeter")
          .child("window")
          .fail(given ? given->mark() : v_.scenario_mark,
                "an integrating polarimeter reads the output's path through the period: it needs hold_intervals > 0");
    }
  }

  // Counted before any point is built: a sweep too large is refused, not attempted.
  void check_count(std::size_t n, const Mark& at) const {
    std::size_t cells = 0;
    for (const SweepPoint& p : cfg_.points) cells += p.strategies.size();
    const auto count = [](std::size_t k) { return k == SIZE_MAX ? std::string("more than 2^64") : std::to_string(k); };
    if (n > kMaxSweepPoints || cfg_.points.size() + n > kMaxSweepPoints)
      top_where_.fail(at, fmt::format("the sweeps make {} points{}: at most {} are supported", count(n),
                                      cfg_.points.empty() ? "" : " more", kMaxSweepPoints));
    const std::size_t strategies = v_.strategies.size();
    if (n > (kMaxCells - cells) / std::max<std::size_t>(1, strategies))
      top_where_.fail(
          at, fmt::format("{} points x {} strategies{}: at most {} (point, strategy) pairs are supported", count(n),
                          strategies, cells == 0 ? "" : fmt::format(" after {} more", cells), kMaxCells));
  }

  // The point with its variant's strategies, fitted to its device.
  void add(SweepPoint p) {
    p.variant = v_.name;
    p.description = v_.description;
    p.strategies = v_.strategies;
    const std::size_t stages = p.scenario.device.stages.size();
    for (StrategySpec& st : p.strategies) {
      resolve_driven_stages(st, static_cast<int>(stages));
      if (st.calibration_name == "none") continue;
      for (PropertyInfo& i : calibration_error_properties(stages)) st.calibration.properties.push_back(std::move(i));
    }
    for (const auto& av : p.axes)
      if (std::find(cfg_.axis_names.begin(), cfg_.axis_names.end(), av.axis) == cfg_.axis_names.end())
        cfg_.axis_names.push_back(av.axis);
    cfg_.points.push_back(std::move(p));
  }

  const VariantInput& v_;
  const Registry& reg_;
  ExperimentConfig& cfg_;
  const Entries clock_;
  const Where top_where_;
};

}  // namespace

void build_points(const VariantInput& variant, const Registry& reg, ExperimentConfig& cfg) {
  PointPlan(variant, reg, cfg).run();
}

}  // namespace poltrack
