// poltrack: run experiment configurations and list what can be configured.
#include <CLI/CLI.hpp>
#include <iostream>

#include "commands.hpp"
#include "registrations.hpp"

int main(int argc, char** argv) {
  CLI::App app{"poltrack: Monte Carlo benchmark of polarization tracking strategies"};
  app.require_subcommand(1);
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("poltrack: ") + e.what() + " (see poltrack --help)\n";
  });

  poltrack::RunCommand run;
  std::int64_t trials = 0;
  std::uint64_t seed = 0;
  auto* run_cmd = app.add_subcommand("run", "run an experiment configuration");
  run_cmd->add_option("CONFIG", run.config, "experiment YAML file")->required();
  auto* trials_opt = run_cmd->add_option("--trials", trials, "trials per strategy and variant (overrides the config)")
                         ->check(CLI::Range(std::int64_t{1}, std::int64_t{1000000000}));
  auto* seed_opt = run_cmd->add_option("--seed", seed, "master seed (overrides the config)")
                       ->check(CLI::Range(std::uint64_t{0}, std::uint64_t{9007199254740991}));
  run_cmd->add_option("--out", run.out, "results folder (default results/<experiment>/)");
  run_cmd->add_option("--threads", run.threads, "worker threads (default: all cores)")
      ->check(CLI::Range(1, 1024));
  run_cmd->add_flag("--quiet", run.quiet, "no progress bar");
  run_cmd->add_flag("--force", run.force, "replace results of another configuration in the folder");
  auto* list_cmd = app.add_subcommand("list", "list strategies and plants with their parameters");

  poltrack::RenderCommand render;
  std::int64_t render_trial = 0;
  auto* render_cmd = app.add_subcommand("render", "draw figures from a results folder (never re-runs a simulation)");
  render_cmd->add_option("RESULTS_DIR", render.results, "results folder of a run")->required();
  auto* render_trial_opt = render_cmd->add_option("--trial", render_trial, "only this traced trial")->check(CLI::NonNegativeNumber);
  render_cmd->add_option("--out", render.out, "figures folder (default RESULTS_DIR/figures)");
  render_cmd->add_option("--size", render.size, "image width and height in pixels")->check(CLI::Range(64, 8192));
  render_cmd->add_option("--azimuth", render.azimuth, "view azimuth from +S1 toward +S2, deg")->check(CLI::Range(-360.0, 360.0));
  render_cmd->add_option("--elevation", render.elevation, "view elevation above the equator, deg")->check(CLI::Range(-90.0, 90.0));
  render_cmd->add_option("--point-size", render.point_size, "diameter of a plotted SOP, pixels")->check(CLI::Range(0.5, 64.0));
  render_cmd->add_option("--samples", render.samples, "supersampling per axis (1 = none)")->check(CLI::Range(1, 8));
  bool no_sphere = false, no_timeseries = false, no_comparison = false, no_ecdf = false;
  render_cmd->add_flag("--no-sphere", no_sphere, "skip the Poincaré-sphere figures");
  render_cmd->add_flag("--no-timeseries", no_timeseries, "skip the time-series figures");
  render_cmd->add_flag("--no-comparison", no_comparison, "skip the metric-vs-sweep-axis figures");
  render_cmd->add_option("--metric", render.metrics, "metric of the comparison figures (repeatable; default chord_mean, track_chord_p99)");
  render_cmd->add_flag("--no-ecdf", no_ecdf, "skip the periods-to-recover ECDF figures");
  render_cmd->add_flag("--animation", render.animation, "also an MP4 of each traced trial on the sphere (needs ffmpeg)");
  render_cmd->add_option("--frames", render.frames, "frames of each animation")->check(CLI::Range(1, 100000));
  render_cmd->add_option("--fps", render.fps, "animation frames per second")->check(CLI::Range(1, 240));
  render_cmd->add_option("--trail", render.trail, "periods of trajectory behind the current one (0 = all)")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{1000000000}));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  const poltrack::Registry registry = poltrack::make_registry();
  if (*list_cmd) return poltrack::list_command(registry, std::cout);
  if (*render_cmd) {
    if (*render_trial_opt) render.trial = render_trial;
    render.sphere = !no_sphere;
    render.timeseries = !no_timeseries;
    render.comparison = !no_comparison;
    render.ecdf = !no_ecdf;
    return poltrack::render_command(render, std::cout, std::cerr);
  }
  if (*trials_opt) run.trials = trials;
  if (*seed_opt) run.seed = seed;
  for (int i = 0; i < argc; ++i) run.command_line += (i ? " " : "") + std::string(argv[i]);
  try {
    return poltrack::run_command(run, registry, std::cout, std::cerr);
  } catch (const std::exception& e) {
    return poltrack::report_error(e, "", std::cerr);
  }
}
