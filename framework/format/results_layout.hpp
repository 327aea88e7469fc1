// The files poltrack writes into a results folder, named once. The exporter writes
// the exports by these names, the folder's ownership check (engine/results_folder.hpp)
// knows poltrack's own files by them, and render, merge, repair and the tests read
// them from here: a new export is one more entry in kExports, and it cannot be
// written without being known as poltrack's (two lists of one thing once broke a rerun).
//
// A results folder holds, at its top, the store with its journals, the lock, the
// exports, the manifest and the report page; below it traces/<point>/<label>/trial_<k>.csv
// and figures/<kind>…(.png|.svg|.pdf|.mp4). Temporary files (core/temp_file.hpp) may stand
// anywhere inside.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

namespace poltrack::layout {

inline constexpr std::string_view kStore = "results.sqlite";
// What SQLite writes beside the store while it is open.
inline constexpr std::array<std::string_view, 3> kStoreJournals{"results.sqlite-wal", "results.sqlite-shm",
                                                                "results.sqlite-journal"};
inline constexpr std::string_view kLock = ".poltrack.lock";
inline constexpr std::string_view kManifest = "manifest.json";
// The page render writes to show the folder whole (render/report.hpp).
inline constexpr std::string_view kReport = "report.html";

// The exports, in the order the manifest lists them.
enum class Export : std::size_t { summary, comparison, trials, recovery, ert, transient_recovery };
inline constexpr std::array<std::string_view, 6> kExports{"summary.csv",  "comparison.csv", "trials.csv",
                                                          "recovery.csv", "ert.csv",        "transient_recovery.csv"};
constexpr std::string_view file_of(Export e) { return kExports[static_cast<std::size_t>(e)]; }

inline constexpr std::string_view kTraces = "traces";
inline constexpr std::string_view kFigures = "figures";
// The name prefixes of the figures render writes into figures/.
inline constexpr std::array<std::string_view, 9> kFigureKinds{"sphere-",       "timeseries-", "animation-",
                                                              "comparison-",   "ecdf-",       "sop-speeds",
                                                              "distribution-", "heatmap-",    "timeline-"};

// The formats a figure is written in, by extension (the `render:` section's
// `formats`), and the animation's.
inline constexpr std::array<std::string_view, 3> kFigureFormats{"png", "svg", "pdf"};
inline constexpr std::string_view kAnimationFormat = "mp4";

// Whether `name` is one of the files poltrack writes at the top of a results folder.
constexpr bool is_top_file(std::string_view name) {
  if (name == kStore || name == kLock || name == kManifest || name == kReport) return true;
  for (std::string_view j : kStoreJournals)
    if (name == j) return true;
  for (std::string_view e : kExports)
    if (name == e) return true;
  return false;
}

}  // namespace poltrack::layout
