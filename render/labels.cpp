#include "render/labels.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "framework/format/file_names.hpp"

namespace poltrack::render {

namespace {

// "1.2500" -> "1.25", "3.000" -> "3"; the exponent of scientific text kept.
std::string drop_trailing_zeros(std::string s) {
  const std::size_t e = s.find('e');
  std::string exponent = e == std::string::npos ? "" : s.substr(e);
  std::string mantissa = e == std::string::npos ? s : s.substr(0, e);
  if (mantissa.find('.') != std::string::npos) {
    while (!mantissa.empty() && mantissa.back() == '0') mantissa.pop_back();
    if (!mantissa.empty() && mantissa.back() == '.') mantissa.pop_back();
  }
  return mantissa + exponent;
}

}  // namespace

std::string rounded(double v, int significant) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  const int sig = std::clamp(significant, 1, 17);
  if (v == 0) return "0";
  const double a = std::abs(v);
  if (a < 1e-3 || a >= 1e6) return drop_trailing_zeros(fmt::format("{:.{}e}", v, sig - 1));
  // Digits after the point that keep `sig` significant ones, from the rounded value's
  // magnitude (9999.7 to 4 digits is 10000, not 9999.7).
  const double r = std::stod(fmt::format("{:.{}e}", v, sig - 1));
  const int magnitude = static_cast<int>(std::floor(std::log10(std::abs(r))));
  const int decimals = std::max(0, sig - 1 - magnitude);
  return drop_trailing_zeros(fmt::format("{:.{}f}", r, decimals));
}

std::string rounded_text(const std::string& value, int significant) {
  if (value.empty()) return value;
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (end != value.c_str() + value.size() || !std::isfinite(v)) return value;
  return rounded(v, significant);
}

std::string sweep_text(const std::vector<SweepValue>& values, const std::map<std::string, std::string>& units) {
  std::string out;
  for (const SweepValue& v : values) {
    const auto u = units.find(v.axis);
    const bool unit = u != units.end() && !u->second.empty() && u->second != "1";
    out +=
        fmt::format("{}{} = {}{}", out.empty() ? "" : ", ", v.axis, rounded_text(v.value), unit ? " " + u->second : "");
  }
  return out;
}

std::string quantity_label(const std::string& name, const std::string& unit) {
  return unit.empty() || unit == "1" ? name : fmt::format("{} ({})", name, unit);
}

std::string short_definition(const std::string& definition, const std::string& fallback, std::size_t max) {
  if (definition.empty()) return fallback;
  std::string s = definition;
  for (const char* stop : {": ", "; ", " ("}) {
    const std::size_t at = s.find(stop);
    if (at != std::string::npos && at >= 12) s.resize(at);
  }
  if (s.size() <= max) return s;
  std::size_t cut = s.rfind(' ', max - 1);
  if (cut == std::string::npos || cut < 12) cut = max - 1;
  return s.substr(0, cut) + "…";
}

std::vector<std::string> trial_title(const Manifest& manifest, std::int64_t point, const std::string& label,
                                     std::int64_t trial) {
  const ManifestStrategy* s = manifest.strategy(point, label);
  std::string who = label;
  if (!s)  // traces spell labels file-safe: find the manifest's own
    for (const ManifestStrategy& m : manifest.strategies)
      if (m.point == point && file_safe(m.label) == label) s = &m;
  if (s) who = s->label;
  const bool oracle = s && s->oracle && who.find("oracle") == std::string::npos;
  std::string first =
      (manifest.experiment.empty() ? "" : manifest.experiment + ": ") + who + (oracle ? " (oracle)" : "");
  const std::optional<ManifestPoint> p = manifest.point(point);
  std::string second = fmt::format("point {}", point);
  if (p && !p->variant.empty() && p->variant != "default") second += ", variant " + p->variant;
  const std::string values = p ? sweep_text(p->axes, manifest.axis_units) : "";
  if (!values.empty()) second += ": " + values;
  second += fmt::format("; trial {}", trial);
  return {first, second};
}

}  // namespace poltrack::render
