// Experiment configuration: the YAML schema, its validation, and the resolved
// (normalized) form the runner and the manifests use. The schema is documented
// in docs/configuration.md.
//
// A file holds one experiment; `variants` name versions of it that override parts
// of `scenario` (key by key) or replace `strategies`. Without `variants` the
// experiment has one variant called "default". Scalars may be sweeps (sweep.hpp):
// scenario and clock axes multiply a variant into sweep points; strategy-parameter
// axes multiply a strategy into several at every point. Loading validates every
// value and throws InputError (file:line:col: key: message) before anything runs.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "framework/config/registry.hpp"
#include "framework/config/sweep.hpp"
#include "framework/config/tree.hpp"
#include "framework/config/tree_json.hpp"
#include "framework/core/range.hpp"
#include "framework/format/figure_options.hpp"
#include "framework/hardware/device.hpp"
#include "framework/hardware/device_model.hpp"
#include "framework/hardware/polarimeter.hpp"
#include "framework/loop/metrics.hpp"
#include "framework/loop/plant.hpp"

namespace poltrack {

// Sweep points per experiment, strategies per point, and (point, strategy) cells
// in all: counted from the sweeps before anything is built, so that the resolved
// configuration, its manifest and the store's merged histograms (about 10 kB per
// cell) stay within memory. The random streams could address 2^24 points.
inline constexpr std::size_t kMaxSweepPoints = 100000;
inline constexpr std::size_t kMaxStrategies = 10000;
inline constexpr std::size_t kMaxCells = 100000;

// Error of the strategy's estimated device parameters: each estimated parameter is
// the true one plus error_mean + error_sd * N(0, 1), drawn from the calibration
// stream (the reference code: 0.1 (N(0,1) - 0.5), i.e. mean -0.05 V, sd 0.1 V).
struct CalibrationOptions {
  double error_mean = -0.05;  // V
  double error_sd = 0.1;      // V
  template <class S>
  static void describe(S& s) {
    s.number("error_mean", &CalibrationOptions::error_mean, "V", "mean error of each estimated device parameter",
             between(-kMaxVolts, kMaxVolts))
        .number("error_sd", &CalibrationOptions::error_sd, "V", "standard deviation of that error",
                between(0, kMaxVolts))
        .plausible("error_sd", 0, 5, "mV");
  }
};

struct ScenarioSpec {
  Stokes start_sop{0.0, 0.0, 1.0};
  std::string drift_name, targets_name;
  Built<Drift> drift;
  Built<TargetSchedule> targets;
  DeviceOptions device;  // the module: stages, spread, range, initial voltages
  std::string device_model_name = "linbo3";
  Built<DeviceModel> device_model;              // its dynamics, built with the trial's DeviceModelContext
  std::vector<PropertyInfo> device_properties;  // the true parameters, when drawn per trial
  PolarimeterOptions polarimeter;
  CalibrationOptions calibration;
};

// The value of one sweep axis at a point or for a strategy.
struct AxisValue {
  std::string axis;   // axis name, e.g. "drift.speed" or "hybrid.eps"
  std::string value;  // as written in outputs
  std::string param;  // of a strategy's own axis, the swept parameter ("eps"); "" otherwise
};

struct StrategySpec {
  std::string label;  // unique within a point; names the strategy in outputs
  std::string base;   // the label before its own sweep values (format/names.hpp)
  std::string name;   // registry name
  Built<Strategy> built;
  std::string calibration_name = "none";  // its calibration stage's method
  Built<Calibration> calibration;         // its properties: the plugin's, then each fitted parameter's error
  std::vector<AxisValue> axes;            // strategy-parameter sweep values
  // The stages it drives, the first n in the light's path (`driven_stages`; by
  // default as many as the strategy can drive). The rest hold their initial voltages.
  int driven_stages = 0;     // resolved per point against the device; 0 before
  int driven_requested = 0;  // as written, 0 = not given
  Where driven_where;        // where it was written, for errors found per point
  Mark driven_mark;
  int max_stages = 0;  // the strategy's own limit, 0 = any
};

// One sweep point: a variant with one combination of its scenario axes. All
// strategies at a point see the same trials (common random numbers); the point's
// index keys the random streams.
struct SweepPoint {
  std::string variant;
  std::string description;
  std::vector<AxisValue> axes;  // scenario (and clock) sweep values
  TrialClock clock;
  ScenarioSpec scenario;
  std::vector<StrategySpec> strategies;
  const StrategySpec& strategy(std::int32_t s) const { return strategies.at(static_cast<std::size_t>(s)); }
};

// Optional stopping rule: after the first `trials` trials, add batches of
// `batch` trials at a point while any strategy's 95% CI half-width of `metric`
// exceeds `half_width`, up to `max_trials`.
struct StopRule {
  bool enabled = false;
  std::string metric;
  double half_width = 0.0;
  std::int64_t batch = 50;
  std::int64_t max_trials = 10000;
  // `enabled` is set by the section's presence. The metric's name depends on the
  // experiment's recovery thresholds: checked by the reader.
  template <class S>
  static void describe(S& s) {
    s.text("metric", &StopRule::metric, "the metric whose mean must be known well enough (a metric name)")
        .number("half_width", &StopRule::half_width, "metric's unit", "target 95% CI half-width of its mean",
                positive())
        .integer("batch", &StopRule::batch, "count", "trials added per batch", between(1, 1e9))
        .integer("max_trials", &StopRule::max_trials, "count", "cap on trials per strategy and point", between(1, 1e9))
        .require("metric")
        .require("half_width");
  }
};

// What one run may use, checked against an estimate of its cost before anything
// is allocated or written (engine/run_cost.hpp). 0 = the machine's default: half of
// its physical memory; the free space of the results folder's file system.
struct RunLimits {
  double memory = 0.0;  // MiB
  double disk = 0.0;    // MiB
  template <class S>
  static void describe(S& s) {
    s.number("memory", &RunLimits::memory, "MiB",
             "most memory the run may need by its estimate (0 = half the machine's physical memory)", at_least(0))
        .number("disk", &RunLimits::disk, "MiB",
                "most disk the store and traces may need by the estimate (0 = the file system's free space)",
                at_least(0));
  }
};

struct ExperimentConfig {
  std::string file;
  std::string source;  // the file's text as read: a store keeps it, so `poltrack merge` reads the same configuration
  std::string experiment;
  std::string description;
  std::uint64_t seed = 1;
  std::int64_t trials = 100;
  std::vector<std::int64_t> traces;  // trial indices whose per-period traces are written
  std::string baseline;              // label paired comparisons refer to ("" = first strategy)
  StopRule stop;
  FigureOptions render;
  RecoveryThresholds recovery;       // the `recovery` key: chords recovery is timed to
  int hold_intervals = 0;            // the `hold_intervals` key: the continuous-time metrics' quadrature
  RunLimits limits;                  // the `limits` key (not part of the identity)
  MetricTable metrics;               // metric names and definitions with those thresholds
  std::vector<std::string> plugins;  // plugin libraries as `plugins:` names them (relative to the file's folder)
  std::vector<SweepPoint> points;
  std::vector<std::string> axis_names;  // every axis, in order of appearance

  // The points and their strategies by the indices a TrialKey carries.
  std::int32_t point_count() const { return static_cast<std::int32_t>(points.size()); }
  const SweepPoint& point(std::int32_t p) const { return points.at(static_cast<std::size_t>(p)); }
  std::int32_t strategy_count(std::int32_t p) const { return static_cast<std::int32_t>(point(p).strategies.size()); }
  const StrategySpec& strategy(std::int32_t p, std::int32_t s) const { return point(p).strategy(s); }
  struct AxisInfo {
    std::string unit;   // of the swept parameter ("" if unitless)
    std::string scale;  // "list", "linear" or "log", as the config swept it
  };
  std::map<std::string, AxisInfo> axis_info;  // by axis name

  // Values the schemas allow but that are unlikely (units.hpp), located as input
  // errors are: the console and the manifest show them; `run --strict` refuses them.
  std::vector<std::string> warnings;

  nlohmann::json normalized;  // the resolved configuration, for manifests
  std::string hash;           // FNV-1a 64 of normalized, hex
  std::string identity;       // hash of what determines a trial's numbers (not trials, stop, traces)
};

// The schema of a config's `render:` section — also the flags of `poltrack render`.
const Schema<FigureOptions>& figure_schema();

// The top-level options the command line of `poltrack run` may override (trials,
// seed), as their schema describes them.
std::vector<ParamInfo> override_params();

// The framework's own sections of an experiment file (not a plugin's), each as its
// schema describes it: `path` where it stands ("" = the top level,
// "scenario.polarimeter", "scenario.device.stages[]", ...) and what it is for.
struct OptionSection {
  std::string path, doc;
  std::vector<ParamInfo> params;
};
std::vector<OptionSection> framework_sections();

struct Overrides {
  std::optional<std::int64_t> trials;
  std::optional<std::uint64_t> seed;
};

// An experiment file read and parsed once: the plugins it names are loaded from its
// tree before the registry reads the whole of it. Throws the located error of a file
// that cannot be read or is not YAML.
struct ConfigDocument {
  std::string path;  // as given: what it names relative to itself is found from its folder
  std::string file;  // as messages name it (path, printable)
  std::string text;  // kept in the store, as written
  Tree tree;
};
ConfigDocument read_config_document(const std::string& path);
ConfigDocument parse_config_document(std::string yaml_text, const std::string& file);

ExperimentConfig parse_experiment(const ConfigDocument& doc, const Registry& registry, const Overrides& overrides = {});

// The same from a file, or from YAML text (`file` names it in messages).
ExperimentConfig load_experiment(const std::string& path, const Registry& registry, const Overrides& overrides = {});
ExperimentConfig parse_experiment(const std::string& yaml_text, const std::string& file, const Registry& registry,
                                  const Overrides& overrides = {});

// Builds the normalized JSON and hash of cfg (done by the loaders).
void normalize(ExperimentConfig& cfg);

}  // namespace poltrack
