// The distribution of a metric over the trials, per sweep point: one box per strategy
// (the median, the quartiles, whiskers to the furthest values within 1.5 interquartile
// ranges, the values beyond as dots) with the mean as the strategy's marker and its
// 95% BCa bootstrap interval (bootstrap.hpp) as a black bar — drawn from trials.csv,
// so a single-point experiment gets a figure too. Strategies in the summary's order,
// each in its own style (strategy_style.hpp). The y axis is logarithmic when every
// value is positive and they span at least a factor of 100.
//
// File: distribution-<point>-<metric>.<format> (format/file_names.hpp's point name).
//
// Thread-safety: PLplot figures are serialized (see plplot_figure.hpp).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "framework/format/manifest.hpp"
#include "render/figure_format.hpp"

namespace poltrack::render {

struct DistributionOptions {
  std::vector<std::string> metrics{"chord_mean"};  // columns of trials.csv
  int width = 900, height = 650;                   // pixels
  std::vector<FigureFormat> formats{FigureFormat::png};
};

// The quantities a box shows, from finite values (NaN with none).
struct BoxStats {
  double q1 = 0, median = 0, q3 = 0, low = 0, high = 0;  // low, high: the whiskers' ends
  std::vector<double> outliers;
  std::size_t n = 0;
};
BoxStats box_stats(std::vector<double> values);

// Writes the figures into out_dir and returns them (none when the folder has no
// trials.csv). Throws poltrack::Error (bad_input) for a metric trials.csv lacks (listing
// the metrics of the manifest) or a bad size; std::runtime_error "file:line: what" for a
// malformed trials.csv, or "<file>: what" when a figure cannot be written.
std::vector<std::filesystem::path> render_distributions(const std::filesystem::path& results_dir,
                                                        const Manifest& manifest, const DistributionOptions& opt,
                                                        const std::filesystem::path& out_dir);

}  // namespace poltrack::render
