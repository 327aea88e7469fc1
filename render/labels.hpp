// The words and numbers a figure prints: numbers rounded to their significance, a
// quantity's label with its unit, a sweep point's values with their units.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "framework/format/manifest.hpp"

namespace poltrack::render {

// `v` to `significant` digits (1..17), trailing zeros dropped: positional between 1e-3
// and 1e6 ("6283", "0.0125", "3e+04" never), else scientific ("1.25e-05"); "nan",
// "inf", "-inf" for those.
std::string rounded(double v, int significant = 4);

// A value as outputs write it ("6283.185307179586") rounded when it is a number.
std::string rounded_text(const std::string& value, int significant = 4);

// "drift.rate = 6283 rad/s, drift.linewidth = 199 Hz": sweep values with the
// manifest's axis units (Manifest::axis_units); "" for none.
std::string sweep_text(const std::vector<SweepValue>& values, const std::map<std::string, std::string>& units);

// A quantity's label: its name and unit ("time_chord_mean (1)" is "time_chord_mean");
// no unit for a dimensionless "1".
std::string quantity_label(const std::string& name, const std::string& unit);

// A quantity's definition short enough for an axis: up to its first ": ", "; " or " ("
// when that keeps a dozen characters, then at most `max` characters cut at a word
// (with "…"); `fallback` (the quantity's name) when the definition is empty.
std::string short_definition(const std::string& definition, const std::string& fallback, std::size_t max = 52);

// The lines that title a figure of one trial: "<experiment>: <label> (oracle)" and
// "point P[, variant V]: <sweep values>; trial K".
std::vector<std::string> trial_title(const Manifest& manifest, std::int64_t point, const std::string& label,
                                     std::int64_t trial);

}  // namespace poltrack::render
