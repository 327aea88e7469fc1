// Every number the schemas accept is one the models can take: each numeric option of
// every built-in plugin and scenario section, set to either end of its range, either
// runs to finite estimates and metrics or is refused as bad input with a message — never
// an inf in the store, a non-finite voltage (an internal error) or a library's own
// exception after the trials ran (calibration error_sd 1e308 overflowed that way).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "framework/config/config.hpp"
#include "framework/engine/runner.hpp"
#include "tests/plant_support.hpp"

namespace poltrack {
namespace {

using test::builtin_registry;

// A flat YAML mapping, key by key in order.
struct Mapping {
  std::vector<std::pair<std::string, std::string>> entries;
  Mapping& set(const std::string& key, const std::string& value) {
    for (auto& [k, v] : entries)
      if (k == key) {
        v = value;
        return *this;
      }
    entries.emplace_back(key, value);
    return *this;
  }
  std::string yaml() const {
    std::string out = "{";
    for (const auto& [k, v] : entries) out += (out.size() > 1 ? ", " : "") + k + ": " + v;
    return out + "}";
  }
};

// The scenario's sections and the strategies' list.
struct Sections {
  Mapping drift{{{"plant", "paper_arcs"}, {"speed", "6283.185307179586"}, {"every", "5"}}};
  Mapping targets{{{"plant", "switching"}, {"every", "20"}, {"order", "random"}}};
  Mapping stage{{{"v_pi", "-10.5"}, {"v0", "9.5"}, {"va_bias", "-0.5"}, {"vc_bias", "0.5"}}};
  Mapping spread;
  Mapping device{{{"v_limit", "70"}}};
  Mapping polarimeter{{{"noise", "0.004"}}};
  Mapping calibration{{{"error_mean", "-0.05"}, {"error_sd", "0.1"}}};
  std::string strategies = "[{strategy: hybrid}, {strategy: predictive}, {strategy: nlopt}]";

  std::string yaml() const {
    Mapping d = device;
    d.set("stages", "[" + stage.yaml() + "]");
    if (!spread.entries.empty()) d.set("spread", spread.yaml());
    return fmt::format(
        "experiment: extremes\ntrials: 1\nperiods: 64\nseed: 3\nscenario:\n  drift: {}\n  targets: {}\n"
        "  device: {}\n  polarimeter: {}\n  calibration: {}\nstrategies: {}\n",
        drift.yaml(), targets.yaml(), d.yaml(), polarimeter.yaml(), calibration.yaml(), strategies);
  }
};

// The ends of a range, each just inside when the end is open; integers rounded inwards.
std::vector<double> ends(const ParamInfo& p) {
  std::vector<double> out;
  for (const auto& [x, open, inward] :
       {std::tuple{p.range.lo, p.range.lo_open, p.range.hi}, std::tuple{p.range.hi, p.range.hi_open, p.range.lo}}) {
    double v = open ? std::nextafter(x, inward) : x;
    if (p.kind == ParamInfo::Kind::integer) v = x < inward ? std::ceil(v) : std::floor(v);
    out.push_back(v);
  }
  return out;
}

bool numeric(const ParamInfo& p) {
  return !p.alias && (p.kind == ParamInfo::Kind::number || p.kind == ParamInfo::Kind::integer);
}

std::string value_text(const ParamInfo& p, double v) {
  return p.kind == ParamInfo::Kind::integer ? fmt::format("{}", static_cast<long long>(v)) : fmt::format("{:.17g}", v);
}

// What the cases of a test came to; the refusals are shown, so that none passes by a
// mistake of the test (a key written twice is bad input too).
struct Tally {
  int ran = 0;
  std::vector<std::string> refused;
  ~Tally() {
    for (const std::string& r : refused) std::cout << "refused: " << r << "\n";
    std::cout << ran << " ran, " << refused.size() << " refused\n";
    EXPECT_GT(ran, 3 * static_cast<int>(refused.size()));
  }
};

// What became of one configuration: "" when it ran finite or the schema refused it as
// bad input. Any error once a trial runs is a failure: what passes the schema must run.
std::string outcome(const std::string& yaml, Tally& tally) {
  std::optional<ExperimentConfig> cfg;
  try {
    cfg = parse_experiment(yaml, "extremes.yaml", builtin_registry());
  } catch (const Error& e) {
    if (e.category() != ErrorCategory::bad_input) return fmt::format("an error that is not bad input: {}", e.what());
    tally.refused.push_back(e.what());
    return "";
  }
  try {
    for (std::int32_t p = 0; p < static_cast<std::int32_t>(cfg->points.size()); ++p)
      for (std::int32_t s = 0; s < cfg->strategy_count(p); ++s)
        for (const StageParams& e : run_trial(*cfg, TrialKey{p, s, 0}).estimated)  // finite, as it checks
          for (const double x : {e.v_pi, e.v0, e.va_bias, e.vc_bias})
            if (!(std::abs(x) <= kMaxMagnitude)) return fmt::format("an estimated stage parameter of {} V", x);
    ++tally.ran;
    return "";
  } catch (const std::exception& e) {
    return fmt::format("a trial failed: {}", e.what());
  }
}

// Each numeric option of `params`, at each end, put into the sections by `place`.
template <class Place>
void expect_every_end_runs(const std::string& who, const std::vector<ParamInfo>& params, Tally& tally, Place place) {
  for (const ParamInfo& p : params) {
    if (!numeric(p)) continue;
    for (const double v : ends(p)) {
      Sections s;
      place(s, p.name, value_text(p, v));
      EXPECT_EQ(outcome(s.yaml(), tally), "") << who << "." << p.name << " = " << value_text(p, v);
    }
  }
}

// Plugins with a required option other than the one varied are left to their own tests.
template <class Product>
bool needs_more(const Plugin<Product>& plugin) {
  for (const ParamInfo& p : plugin.params)
    if (p.required) return true;
  return false;
}

TEST(OptionExtremes, EveryStrategyOptionAtEitherEndRunsFiniteOrIsRefused) {
  Tally tally;
  for (const auto& [name, plugin] : builtin_registry().strategies.all()) {
    if (needs_more(plugin)) continue;
    expect_every_end_runs(name, plugin.params, tally,
                          [&, name = name](Sections& s, const std::string& k, const std::string& v) {
                            s.strategies = fmt::format("[{{strategy: {}, {}: {}}}]", name, k, v);
                          });
  }
}

TEST(OptionExtremes, EveryDriftAndTargetOptionAtEitherEndRunsFiniteOrIsRefused) {
  Tally tally;
  for (const auto& [name, plugin] : builtin_registry().drifts.all()) {
    if (needs_more(plugin)) continue;
    expect_every_end_runs("drift " + name, plugin.params, tally,
                          [&, name = name](Sections& s, const std::string& k, const std::string& v) {
                            s.drift = Mapping{{{"plant", name}}}.set(k, v);
                          });
  }
  for (const auto& [name, plugin] : builtin_registry().targets.all()) {
    if (needs_more(plugin)) continue;
    expect_every_end_runs("targets " + name, plugin.params, tally,
                          [&, name = name](Sections& s, const std::string& k, const std::string& v) {
                            s.targets = Mapping{{{"plant", name}}}.set(k, v);
                          });
  }
}

TEST(OptionExtremes, EveryDeviceAndCalibrationOptionAtEitherEndRunsFiniteOrIsRefused) {
  Tally tally;
  for (const auto& [name, plugin] : builtin_registry().devices.all())
    expect_every_end_runs("device model " + name, plugin.params, tally,
                          [&, name = name](Sections& s, const std::string& k, const std::string& v) {
                            s.device.set("model", name).set(k, v);
                          });
  for (const auto& [name, plugin] : builtin_registry().calibrations.all())
    expect_every_end_runs("calibration " + name, plugin.params, tally,
                          [&, name = name](Sections& s, const std::string& k, const std::string& v) {
                            s.strategies = fmt::format("[{{strategy: hybrid, calibration: {}}}]",
                                                       Mapping{{{"method", name}}}.set(k, v).yaml());
                          });
}

TEST(OptionExtremes, EveryScenarioSectionOptionAtEitherEndRunsFiniteOrIsRefused) {
  Tally tally;
  const std::map<std::string, Mapping Sections::*> member = {{"scenario.device", &Sections::device},
                                                             {"scenario.device.stages[]", &Sections::stage},
                                                             {"scenario.device.spread", &Sections::spread},
                                                             {"scenario.polarimeter", &Sections::polarimeter},
                                                             {"scenario.calibration", &Sections::calibration}};
  int sections = 0;
  for (const OptionSection& section : framework_sections()) {
    const auto it = member.find(section.path);
    if (it == member.end()) continue;  // the run's own sections (trials, stop, render, limits)
    ++sections;
    expect_every_end_runs(
        section.path, section.params, tally,
        [&](Sections& s, const std::string& k, const std::string& v) { (s.*(it->second)).set(k, v); });
  }
  EXPECT_EQ(sections, 5);
}

// The backstop in every trial: a non-finite estimate or an infinite metric is an error
// naming the file, the trial and what to check, before the trial can be stored.
TEST(OptionExtremes, ANonFiniteEstimateOrMetricIsAnErrorNamingTheTrial) {
  const ExperimentConfig cfg = parse_experiment(Sections{}.yaml(), "extremes.yaml", builtin_registry());
  const TrialKey key{0, 1, 4};
  std::vector<StageParams> est = cfg.points[0].scenario.device.stages;
  EXPECT_NO_THROW(check_estimates(cfg, key, est));
  est[0].v0 = std::numeric_limits<double>::infinity();
  try {
    check_estimates(cfg, key, est);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::bad_input);
    for (const char* part : {"extremes.yaml", "strategy 'predictive', trial 4", "v0 of stage 1 as inf V",
                             "scenario.calibration (error_mean -0.05 V, error_sd 0.1 V)"})
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
  TrialMetrics m;
  m.values.fill(std::numeric_limits<double>::quiet_NaN());  // undefined: allowed
  EXPECT_NO_THROW(check_metrics(cfg, key, m));
  m[Metric::chord_mean] = -std::numeric_limits<double>::infinity();
  try {
    check_metrics(cfg, key, m);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::internal);
    EXPECT_NE(std::string(e.what()).find("trial 4: the metric chord_mean is -inf"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace poltrack
