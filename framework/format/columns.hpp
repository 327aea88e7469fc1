// The columns of the tables poltrack writes (format/file_names.hpp names the files),
// each name spelled once: report and the trace writer make their headers from these,
// and render finds its columns by them. docs/outputs.md defines each column.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace poltrack::columns {

// Every results table starts with its point's keys, then one column per sweep axis
// (named by the axis), then the strategy at that point.
inline constexpr std::string_view variant = "variant";
inline constexpr std::string_view point = "point";
inline constexpr std::string_view strategy = "strategy";            // its label
inline constexpr std::string_view strategy_name = "strategy_name";  // its registry name
inline constexpr std::string_view oracle = "oracle";                // 1 when it read the true state
inline constexpr std::array<std::string_view, 2> kPointKeys = {variant, point};
inline constexpr std::array<std::string_view, 3> kStrategy = {strategy, strategy_name, oracle};

// trials.csv, after the strategy: the trial, the master seed, then the calibrated
// estimates of every stage, the metrics and the properties.
inline constexpr std::array<std::string_view, 2> kTrial = {"trial", "seed"};
// The calibrated estimate of a stage parameter: estimate("v_pi", 1) -> "est_v_pi_s1".
std::string estimate(std::string_view param, std::size_t stage);

// summary.csv, after the strategy: the trials, the rank, then the moments of every
// metric and property (or, of a right-censored property, its Kaplan-Meier median).
inline constexpr std::string_view trials = "trials";
inline constexpr std::array<std::string_view, 2> kSummary = {trials, "rank_chord_mean"};
inline constexpr std::string_view mean = "mean", ci95_lo = "ci95_lo", ci95_hi = "ci95_hi";  // the t-interval
inline constexpr std::string_view n = "n";  // the trials whose value is defined
inline constexpr std::array<std::string_view, 5> kMoments = {mean, "sd", ci95_lo, ci95_hi, n};
inline constexpr std::array<std::string_view, 5> kKaplanMeier = {"km_median", "km_ci95_lo", "km_ci95_hi", "events",
                                                                 "censored"};
// A column of a metric or property: of("chord_mean", "ci95_lo") -> "chord_mean_ci95_lo".
std::string of(std::string_view name, std::string_view suffix);
// The pooled percentiles of the error over every period of every trial:
// pooled("track_angle", "p99") -> "pooled_track_angle_p99".
inline constexpr std::array<std::string_view, 4> kPooledKinds = {"chord", "track_chord", "angle", "track_angle"};
inline constexpr std::array<std::string_view, 4> kPooledPercentiles = {"p50", "p90", "p99", "p999"};
std::string pooled(std::string_view kind, std::string_view percentile);

// comparison.csv, after the strategy.
inline constexpr std::array<std::string_view, 9> kComparison = {
    "baseline", "metric", "unit", "pairs", "mean_diff", "sd_diff", "ci95_lo", "ci95_hi", "wilcoxon_p"};
// recovery_ecdf.csv and transient_ecdf.csv, after the strategy.
inline constexpr std::string_view threshold = "threshold";
inline constexpr std::string_view periods = "periods";
inline constexpr std::string_view recovered = "recovered";
inline constexpr std::string_view events = "events";
inline constexpr std::array<std::string_view, 4> kRecovery = {threshold, periods, recovered, events};
// ert.csv, after the strategy.
inline constexpr std::array<std::string_view, 8> kErt = {"event",         threshold, events,        recovered,
                                                         "periods_spent", "ert",     "ert_ci95_lo", "ert_ci95_hi"};

// A trace, one row per period: the period and its time, the input SOP, each stage's
// applied voltages, the output, reading and target SOPs, the errors, the phase and
// whether the strategy is an oracle.
namespace trace {
inline constexpr std::string_view period = "period";
inline constexpr std::string_view t_s = "t_s";
inline constexpr std::string_view chord = "chord";
inline constexpr std::string_view phase = "phase";
inline constexpr std::string_view oracle = "oracle";
// The three components of an SOP column: sop("s_in", 1) -> "s_in1".
inline constexpr std::string_view s_in = "s_in", s_out = "s_out", meas = "meas", target = "target";
std::string sop(std::string_view name, int component);
// Every column of a trace of a device of `stages` stages, in order.
std::vector<std::string> all(int stages);
}  // namespace trace

// "a,b,c" of a header's columns, each after a comma when `leading`.
template <class List>
std::string join(const List& names, bool leading = false) {
  std::string out;
  for (const auto& n : names) {
    if (leading || !out.empty()) out += ',';
    out += n;
  }
  return out;
}

}  // namespace poltrack::columns
