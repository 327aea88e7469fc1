// A scenario as a configuration gives it: its sections (drift, targets, device,
// polarimeter, calibration) read, overlaid by a variant's, and built into a
// ScenarioSpec; and a plugin section built by its registry.
#pragma once

#include <fmt/format.h>

#include <optional>
#include <string>
#include <string_view>

#include "framework/config/config.hpp"
#include "framework/config/registry.hpp"
#include "framework/config/schema.hpp"

namespace poltrack {

// A mapping of a configuration, and whether it was given.
struct Section {
  Entries entries;
  Mark mark = Mark{};
  bool present = false;
};

Section section_of(const Tree& n, const Where& w);
Section overlay_section(const Section& base, const Section& patch);
// A plugin section: `key: name` picks the plugin; the other keys are its parameters.
// A variant naming another plugin starts from that plugin's defaults.
Section overlay_plugin(const Section& base, const Section& patch, std::string_view key);

template <class Product>
Built<Product> build_plugin(const Section& s, std::string_view key, const PluginRegistry<Product>& reg, const Where& w,
                            std::string& name_out) {
  if (!s.present) w.fail(s.mark, fmt::format("missing required section (give '{}: NAME')", key));
  const Tree* name = find_entry(s.entries, key);
  if (!name) w.child(key).fail(s.mark, fmt::format("missing required key; valid: {}", join_names(reg.names())));
  name_out = parse_text(*name, w.child(key));
  const Plugin<Product>& plugin = reg.find(name_out, w.child(key), *name);
  Entries params;
  for (const auto& e : s.entries)
    if (e.first.text() != key) params.push_back(e);
  return plugin.build(params, w, s.mark);
}

// A scenario's sections as given, before any is built.
struct RawScenario {
  std::optional<Tree> start_sop;
  Section drift, targets, device, polarimeter, calibration;
  Mark mark = Mark{};
};

RawScenario raw_scenario(const Tree& n, const Where& w);
RawScenario overlay_scenario(const RawScenario& base, const RawScenario& patch);

// Builds a scenario. With `partial`, plugin sections that do not name their plant
// are skipped instead of required: that checks a base scenario that variants
// complete, at the base's own key paths.
ScenarioSpec build_scenario(const RawScenario& r, const Mark& where_mark, const Where& w, const Registry& reg,
                            bool partial = false);

}  // namespace poltrack
