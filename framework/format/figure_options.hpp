// What to draw of a results folder and how: a configuration's `render:` section
// (its schema, figure_schema(), is in config/) and the flags of `poltrack render`.
// Here, beside the names of what poltrack writes, so that render, which reads only
// files, takes the options as they are.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace poltrack {

// Figures `poltrack run` draws at the end from the results folder (render/), as
// `poltrack render` would. Not part of the configuration's identity.
struct FigureOptions {
  bool enabled = false;      // a `render:` section is present
  bool sphere = true;        // one Poincaré sphere per traced trial
  bool timeseries = true;    // the paper's time-series figure per traced trial
  std::int64_t size = 800;   // pixels
  double azimuth = 35.0;     // deg
  double elevation = 25.0;   // deg
  double point_size = 4.0;   // pixels
  std::int64_t samples = 4;  // supersampling per axis
  bool comparison = true;    // a metric against each sweep axis, 95% CI bands, per strategy
  std::vector<std::string> metrics{"chord_mean", "track_chord_p99"};  // of the comparison figures
  bool ecdf = true;           // ECDF of periods-to-recover after target changes, per point
  bool speeds = true;         // distribution of the drift's per-period SOP speed, per point
  bool animation = false;     // an MP4 of each traced trial on the sphere (needs ffmpeg)
  std::int64_t frames = 300;  // of each animation
  std::int64_t fps = 30;      // frames per second
  std::int64_t trail = 0;     // periods of trajectory shown behind the current one; 0 = all
  std::string validate() const;
};

}  // namespace poltrack
