// report.html: one page that shows a results folder whole, opened from the folder with
// no server and no network (no script, font or style from elsewhere; its links and
// images are relative paths into the folder). It holds the experiment's conditions
// from the manifest (the run, the options every point shares with their units, what
// varies by point, the strategies), per metric of the figures the summary's mean with
// its 95% BCa bootstrap interval per point and strategy and the paired comparison with
// the baseline, every figure in the figures folder by kind, and links to the exports,
// the manifest and the traces. A small inline script flags a figure that did not load.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "framework/format/manifest.hpp"

namespace poltrack::render {

// The unit of each option a configuration may hold. Keys: a plugin's option under the
// plugin's section and name ("drift[scrambler].rate", "strategy[hybrid].gain",
// "calibration[fit].probes", "device[linbo3].x", "targets[fixed].state"), the
// framework's by their path in a point of the manifest's configuration
// ("scenario.device.stages[].v_pi", "scenario.polarimeter.noise", "period_s").
using OptionUnits = std::map<std::string, std::string>;

struct ReportOptions {
  std::vector<std::string> metrics{"chord_mean"};  // tabulated, as the figures' metrics
  OptionUnits units;                               // of the conditions; an option without one shows none
};

// Writes `file` from the folder's manifest, exports and the figures now in
// `figures_dir`, replacing it at once (a temporary file renamed into place). Throws
// std::runtime_error "file:line: what" for a malformed export, poltrack::Error when
// the file cannot be written.
void write_report(const std::filesystem::path& results_dir, const Manifest& manifest,
                  const std::filesystem::path& figures_dir, const std::filesystem::path& file,
                  const ReportOptions& opt);

}  // namespace poltrack::render
