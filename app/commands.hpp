// The subcommands of the `poltrack` program, callable from tests without a process.
#pragma once

#include <cstdint>
#include <exception>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "framework/config/config.hpp"
#include "framework/engine/executor.hpp"
#include "render/report.hpp"

namespace poltrack {

struct RunCommand {
  std::string config;
  std::optional<std::int64_t> trials;
  std::optional<std::uint64_t> seed;
  std::string out;  // empty: results/<experiment>/
  int threads = 0;  // 0: all cores
  bool quiet = false;
  bool force = false;                // replace a store of another configuration
  bool strict = false;               // the configuration's warnings are errors
  std::optional<std::string> shard;  // "I/N": only shard I of N (none: the whole work list)
  std::string command_line;
  // The configuration file, once read (its plugins are loaded from it first); none:
  // load_run reads `config`.
  std::optional<ConfigDocument> document;
  // What runs the trials, made once the configuration is read (none: this process's
  // threads). Under mpirun, the MPI executor of rank 0.
  std::function<std::unique_ptr<Executor>(const ExperimentConfig&)> executor;
};

struct MergeCommand {
  std::vector<std::string> shards;  // the shards' results folders
  std::string out;                  // the merged results folder
  int threads = 0;                  // for the exports; 0: all cores
  bool force = false;               // replace a store already in `out`
  // Loads the plugins the stored configuration names before it is read.
  std::function<void(const ConfigDocument&)> load_plugins;
  std::string command_line;
};

struct RenderCommand {
  std::string results;                // the results folder
  std::optional<std::int64_t> trial;  // only this trial
  std::string out;                    // default: RESULTS/figures
  FigureOptions figures;              // what to draw and how (the render: section's schema)
  bool nothing_is_error = true;       // false for the run's render: section
  render::OptionUnits units;          // of the report's conditions (option_units.hpp)
};

// The figures the run of a results folder drew (its manifest's render: section), the
// defaults for a folder without one; `poltrack render`'s flags then change them. A
// folder that is missing or has no manifest gets the defaults (render says what is
// wrong); a malformed render section throws, naming the manifest and the key.
FigureOptions folder_figure_options(const std::filesystem::path& results_dir);

// Prints "poltrack: [context: ]what" and returns the exit status of the error's
// category (framework/core/error.hpp): the one place an error becomes a status.
int report_error(const std::exception& e, const std::string& context, std::ostream& err);

// Each returns the process exit status: 0, or report_error's.
int render_command(const RenderCommand& cmd, std::ostream& out, std::ostream& err);
// The configuration `run` runs, with its overrides, checked against its shard; throws
// what is wrong (every MPI rank reads it so).
ExperimentConfig load_run(const RunCommand& cmd, const Registry& registry);
int run_command(const RunCommand& cmd, const Registry& registry, std::ostream& out, std::ostream& err);
// Merges the stores of a job array's shards into one store and its exports (engine/merge.hpp).
int merge_command(const MergeCommand& cmd, const Registry& registry, std::ostream& out, std::ostream& err);
int list_command(const Registry& registry, std::ostream& out);
// Writes the starter experiment (app/starter.hpp) to `file`; refuses a file already
// there unless `force`.
int init_command(const std::string& file, bool force, const Registry& registry, std::ostream& out);
// What `poltrack --version` prints: version, git revision, compiler, the optional parts built.
std::string version_text();
// Checks the store in `dir` and drops what fails (engine/store_integrity.hpp).
int repair_command(const std::string& dir, std::ostream& out, std::ostream& err);

}  // namespace poltrack
