#include "app/starter.hpp"

#include <fmt/format.h>

#include <string_view>

#include "framework/core/version.hpp"

namespace poltrack {
namespace {

// The experiment init writes: what differs from the schemas' defaults, and why.
constexpr std::string_view kDrift = "paper_arcs", kTargets = "switching";
constexpr const char* kStrategies[] = {"hybrid", "oracle", "hold"};
constexpr std::int64_t kTrials = 20;

class Writer {
 public:
  // `key: value`, then the option's unit and meaning as a comment at column 44.
  void option(int indent, const ParamInfo& p, const std::string& value, const std::string& note = "",
              std::string_view dash = "") {
    const std::string head = fmt::format("{:{}}{}{}: {}", "", indent, dash, p.name, value);
    const std::string unit = p.unit.empty() || p.unit == "1" ? "" : "[" + p.unit + "] ";
    text_ += fmt::format("{:<43} # {}{}{}\n", head, unit, p.doc, note);
  }
  void options(int indent, const std::vector<ParamInfo>& params) {
    for (const ParamInfo& p : params)
      if (!p.alias && !p.required) option(indent, p, p.default_value);
  }
  void line(const std::string& s) { text_ += s + "\n"; }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

const OptionSection& section(const std::vector<OptionSection>& all, std::string_view path) {
  for (const OptionSection& s : all)
    if (s.path == path) return s;
  throw Error(ErrorCategory::internal, fmt::format("no option section '{}'", path));
}

template <class Product>
void plugin_section(Writer& w, const char* key, const PluginRegistry<Product>& reg, std::string_view name,
                    const char* kind) {
  w.line(fmt::format("  {}:", key));
  w.line(fmt::format("    plant: {:<32} # the {} (poltrack list shows every one)", name, kind));
  w.options(4, reg.find(std::string(name), Where{"poltrack init", ""}, Tree{}).params);
}

}  // namespace

std::string starter_experiment(const Registry& registry) {
  const std::vector<OptionSection> all = framework_sections();
  Writer w;
  w.line(fmt::format("# A starter experiment written by `poltrack init` (poltrack {}). It runs as it is,", kVersion));
  w.line("# in seconds: `poltrack run FILE --out DIR`. The paper's hybrid strategy, the oracle (a");
  w.line("# reference that reads the true state as of its newest reading, named so in every output;");
  w.line("# `zoh` is the bound for held settings) and hold (no control) on the");
  w.line("# paper's reference drift and targets. Every section shows its options at their defaults,");
  w.line("# each with its unit and meaning; `poltrack list` shows every strategy's and plant's own.");
  w.line("");
  for (const ParamInfo& p : section(all, "").params) {
    if (p.name == "experiment")
      w.option(0, p, "starter");
    else if (p.name == "trials")
      w.option(0, p, std::to_string(kTrials), fmt::format(" (default {})", p.default_value));
    else if (!p.alias)
      w.option(0, p, p.default_value);
  }
  w.line(fmt::format("{:<43} # trial indices whose per-period traces are written (and drawn)", "traces: [0]"));
  w.line("");
  w.line("scenario:");
  w.line(fmt::format("{:<43} # the controller's input SOP at period 0", "  start_sop: [0, 0, 1]"));
  plugin_section(w, "drift", registry.drifts, kDrift, "drift of the input SOP");
  plugin_section(w, "targets", registry.targets, kTargets, "target schedule");
  w.line("  device:");
  w.options(4, section(all, "scenario.device").params);
  w.line("    stages:");
  const std::vector<ParamInfo>& stage = section(all, "scenario.device.stages[]").params;
  for (std::size_t i = 0; i < stage.size(); ++i)  // one stage: a list item, its first key after the dash
    w.option(i == 0 ? 6 : 8, stage[i], stage[i].default_value, "", i == 0 ? "- " : "");
  w.line("    spread:");
  w.options(6, section(all, "scenario.device.spread").params);
  for (const char* s : {"scenario.polarimeter", "scenario.calibration"}) {
    w.line(fmt::format("  {}:", std::string_view(s).substr(9)));
    w.options(4, section(all, s).params);
  }
  w.line("");
  w.line("strategies:");
  for (const char* s : kStrategies)
    w.line(fmt::format("{:<43} # {}", fmt::format("  - {{strategy: {}}}", s),
                       registry.strategies.find(s, Where{"poltrack init", ""}, Tree{}).doc));
  w.line("");
  w.line("# variants:                                 # named versions of the experiment (uncomment to use):");
  w.line("#   - {name: slow, scenario: {drift: {speed: 1 krad/s}}}");
  w.line("#   - {name: fast, scenario: {drift: {speed: 100 krad/s}}}");
  w.line("");
  const RecoveryThresholds recovery;
  w.line(fmt::format("{:<43} # the two chord thresholds recovery is timed to",
                     fmt::format("# recovery: [{}, {}]", recovery.chord[0], recovery.chord[1])));
  w.line(fmt::format("{:<43} # plugin libraries of strategies and plants", "# plugins: [path/to/libmine.so]"));
  w.line("");
  w.line("# stop:                                     # a stopping rule (uncomment to use it):");
  w.line("#   metric: chord_mean                      # the metric whose mean must be known well enough");
  w.line("#   half_width: 0.001                       # target 95% CI half-width of its mean (the metric's unit)");
  w.line("");
  w.line("render:");
  w.options(2, section(all, "render").params);
  w.line("");
  w.line("limits:");
  w.options(2, section(all, "limits").params);
  return w.text();
}

}  // namespace poltrack
