// The range an option's value must lie in, in the option's own unit: stated where an
// options struct describes its fields (its `describe`), checked by the schema that
// reads it (config/schema.hpp).
#pragma once

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <string>

namespace poltrack {

// The largest magnitude any number option takes (in its own unit) unless its range says
// less: a value that passes the schema must not overflow in the models (1e308 V of
// calibration error made the estimates inf after the trials had run).
inline constexpr double kMaxMagnitude = 1e12;

struct Range {
  double lo = -kMaxMagnitude;
  double hi = kMaxMagnitude;
  bool lo_open = false, hi_open = false;
  bool contains(double x) const { return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi); }
  std::string describe() const {
    // Exactly (3.141592653589793, 9007199254740991), but 1e+12 rather than 1000000000000.
    auto text = [](double x) {
      const std::string g = fmt::format("{:g}", x);
      return std::strtod(g.c_str(), nullptr) == x ? g : fmt::format("{}", x);
    };
    std::string s;
    if (std::isfinite(lo)) s += fmt::format("{} {}", lo_open ? ">" : ">=", text(lo));
    if (std::isfinite(hi)) s += fmt::format("{}{} {}", s.empty() ? "" : " and ", hi_open ? "<" : "<=", text(hi));
    return s.empty() ? "finite" : s;
  }
};
inline Range any_finite() { return {}; }
inline Range positive() { return {0.0, kMaxMagnitude, true, false}; }
inline Range at_least(double lo) { return {lo, kMaxMagnitude, false, false}; }
// The largest voltage, V, any option may name (a driver's range, a stage's parameters,
// their spread and calibration error, probe ranges, perturbations and steps): beyond
// any bench's, and far from overflow in the models.
inline constexpr double kMaxVolts = 1e4;
inline Range positive_volts() { return {0.0, kMaxVolts, true, false}; }
inline Range between(double lo, double hi) { return {lo, hi, false, false}; }

}  // namespace poltrack
