// Experiment configuration: the YAML schema, its validation, and the resolved
// (normalized) form the runner and the manifests use. The schema is documented
// in README.md ("Experiment configuration").
//
// A file holds one experiment; `variants` name versions of it that override parts
// of `scenario` (key by key) or replace `strategies`. Without `variants` the
// experiment has one variant called "default". Loading validates everything and
// throws InputError (file:line:col: key: message) before anything is run or written.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "device.hpp"
#include "plant.hpp"
#include "polarimeter.hpp"
#include "registry.hpp"

namespace poltrack {

// Error of the strategy's estimated device parameters: each estimated parameter is
// the true one plus error_mean + error_sd * N(0, 1), drawn from the calibration
// stream (the reference code: 0.1 (N(0,1) - 0.5), i.e. mean -0.05 V, sd 0.1 V).
struct CalibrationOptions {
  double error_mean = -0.05;  // V
  double error_sd = 0.1;      // V
  std::string validate() const { return {}; }
};

struct DeviceOptions {
  std::vector<StageParams> stages{StageParams{}};
  double v_limit = 70.0;         // V
  std::vector<double> initial;   // V, 2 per stage (Va, Vc); empty = all zero
};

struct ScenarioSpec {
  Stokes start_sop{0.0, 0.0, 1.0};
  std::string drift_name, targets_name;
  Built<Drift> drift;
  Built<TargetSchedule> targets;
  DeviceOptions device;
  PolarimeterOptions polarimeter;
  CalibrationOptions calibration;
};

struct StrategySpec {
  std::string label;  // unique within a variant; names the strategy in outputs
  std::string name;   // registry name
  Built<Strategy> built;
};

struct VariantSpec {
  std::string name;
  std::string description;
  ScenarioSpec scenario;
  std::vector<StrategySpec> strategies;
};

struct ExperimentConfig {
  std::string file;
  std::string experiment;
  std::string description;
  std::uint64_t seed = 1;
  std::int64_t trials = 100;
  TrialClock clock;
  std::vector<std::int64_t> traces;  // trial indices whose per-period traces are written
  std::vector<VariantSpec> variants;

  nlohmann::json normalized;  // the resolved configuration, for manifests
  std::string hash;           // FNV-1a 64 of normalized, hex
};

struct Overrides {
  std::optional<std::int64_t> trials;
  std::optional<std::uint64_t> seed;
};

ExperimentConfig load_experiment(const std::string& path, const Registry& registry,
                                 const Overrides& overrides = {});

// The same from YAML text; `file` names it in messages.
ExperimentConfig parse_experiment(const std::string& yaml_text, const std::string& file,
                                  const Registry& registry, const Overrides& overrides = {});

// Builds the normalized JSON and hash of cfg (done by the loaders).
void normalize(ExperimentConfig& cfg);

}  // namespace poltrack
