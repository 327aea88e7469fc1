// The sections of report.html (report.hpp), each an HTML fragment: report.cpp puts
// them on one page. Internal to render.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "framework/format/manifest.hpp"
#include "render/report.hpp"

namespace poltrack::render::report {

// The run (what, when, where, with what) and the options: those every point shares
// with their units, and a table of those that vary by point.
std::string conditions(const Manifest& manifest, const OptionUnits& units);
// Each strategy label once: its style in the figures, kind, oracle or not, settings.
std::string strategies(const Manifest& manifest, const OptionUnits& units);
// Per metric: the mean with its interval per point and strategy, and the paired
// differences with the baseline (comparison.csv).
std::string results(const std::filesystem::path& dir, const Manifest& manifest,
                    const std::vector<std::string>& metrics);
// Every figure in `figures_dir`, grouped by kind, linked relative to `page_dir`.
std::string figures(const std::filesystem::path& figures_dir, const std::filesystem::path& page_dir);
// The exports, the manifest and the traces the manifest lists, linked relative to `page_dir`.
std::string files(const std::filesystem::path& dir, const Manifest& manifest, const std::filesystem::path& page_dir);

// The label as the figures' legends write it, after a swatch of its colour and dash.
std::string strategy_cell(const std::string& label, bool oracle);
// `target` relative to `from_dir`, as a URL path (each segment percent-encoded).
std::string relative_href(const std::filesystem::path& target, const std::filesystem::path& from_dir);

}  // namespace poltrack::render::report
