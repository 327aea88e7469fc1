#include "commands.hpp"

#include <chrono>
#include <filesystem>
#include <ostream>

#include "framework/config.hpp"
#include "framework/environment.hpp"
#include "framework/output.hpp"
#include "framework/runner.hpp"
#include "framework/summary.hpp"

namespace poltrack {

int run_command(const RunCommand& cmd, const Registry& registry, std::ostream& out, std::ostream& err) {
  ExperimentConfig cfg;
  try {
    cfg = load_experiment(cmd.config, registry, Overrides{cmd.trials, cmd.seed});
  } catch (const InputError& e) {
    err << "poltrack: " << e.what() << "\n";
    return 2;
  }
  const std::filesystem::path dir = cmd.out.empty() ? std::filesystem::path("results") / cfg.experiment
                                                    : std::filesystem::path(cmd.out);
  RunInfo info;
  info.command_line = cmd.command_line;
  info.start_utc = utc_now();
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<TrialResult> results;
  try {
    const std::vector<TrialKey> keys = all_trials(cfg);
    results.reserve(keys.size());
    for (const TrialKey& k : keys) results.push_back(run_trial(cfg, k));
  } catch (const StrategyError& e) {
    err << "poltrack: " << e.what() << "\n";
    return 1;
  }
  info.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  info.end_utc = utc_now();
  const std::vector<SummaryRow> rows = summarize(cfg, results);
  try {
    write_outputs(dir, cfg, results, rows, info);
  } catch (const std::exception& e) {
    err << "poltrack: " << dir.string() << ": cannot write the results: " << e.what() << "\n";
    return 1;
  }
  for (std::size_t v = 0; v < cfg.variants.size(); ++v)
    out << summary_table(cfg, rows, static_cast<std::int32_t>(v)) << "\n";
  out << fmt::format("wrote {} ({:.2f} s)\n", dir.string(), info.wall_seconds);
  return 0;
}

namespace {
template <class Product>
void list_plugins(const PluginRegistry<Product>& reg, std::ostream& out) {
  for (const auto& [name, p] : reg.all()) {
    out << fmt::format("  {}: {}\n", name, p.doc);
    for (const ParamInfo& q : p.params)
      out << fmt::format("      {:<12} {:<10} default {:<14} {}{}\n", q.name, q.unit.empty() ? "-" : q.unit,
                         q.default_value, q.doc, " [" + q.type + "]");
  }
}
}  // namespace

int list_command(const Registry& registry, std::ostream& out) {
  out << "strategies (config: strategies: [{strategy: NAME, label: ..., PARAM: value}]):\n";
  list_plugins(registry.strategies, out);
  out << "drift plants (config: scenario.drift: {plant: NAME, PARAM: value}):\n";
  list_plugins(registry.drifts, out);
  out << "target schedules (config: scenario.targets: {plant: NAME, PARAM: value}):\n";
  list_plugins(registry.targets, out);
  return 0;
}

}  // namespace poltrack
