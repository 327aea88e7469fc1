#include "framework/config/units.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <numbers>

namespace poltrack {
namespace {

// One table per dimension: each unit's size in the dimension's first unit. An
// option's unit must be one of a table's names for the table to apply to it.
using Table = std::vector<UnitFactor>;
const std::array<Table, 7>& dimensions() {
  constexpr double deg = std::numbers::pi / 180.0;
  static const std::array<Table, 7> t{
      Table{{"s", 1.0}, {"ms", 1e-3}, {"us", 1e-6}, {"µs", 1e-6}, {"ns", 1e-9}, {"ps", 1e-12}},
      Table{{"rad", 1.0}, {"mrad", 1e-3}, {"urad", 1e-6}, {"µrad", 1e-6}, {"deg", deg}, {"°", deg}},
      Table{{"rad/s", 1.0}, {"krad/s", 1e3}, {"Mrad/s", 1e6}, {"Grad/s", 1e9}, {"deg/s", deg}},
      Table{{"Hz", 1.0}, {"1/s", 1.0}, {"kHz", 1e3}, {"MHz", 1e6}, {"GHz", 1e9}},
      Table{{"V", 1.0}, {"mV", 1e-3}, {"uV", 1e-6}, {"µV", 1e-6}, {"kV", 1e3}},
      Table{{"MiB", 1.0}, {"KiB", 1.0 / 1024}, {"GiB", 1024.0}, {"TiB", 1024.0 * 1024.0}},
      Table{{"dB", 1.0}}};
  return t;
}

thread_local ConfigWarnings* g_innermost = nullptr;
thread_local double g_period = 0.0;

}  // namespace

std::vector<UnitFactor> units_for(std::string_view unit) {
  if (unit.empty() || unit == "1") return {};
  for (const Table& t : dimensions())
    for (const UnitFactor& own : t)
      if (own.name == unit) {
        std::vector<UnitFactor> out{{own.name, 1.0}};
        for (const UnitFactor& u : t)
          if (u.name != own.name) out.push_back({u.name, u.factor / own.factor});
        return out;
      }
  return {{unit, 1.0}};
}

std::optional<double> factor_to(std::string_view unit, std::string_view written) {
  for (const UnitFactor& u : units_for(unit))
    if (u.name == written) return u.factor;
  return std::nullopt;
}

std::optional<WrittenQuantity> split_quantity(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return std::nullopt;
  text.remove_prefix(first);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  WrittenQuantity q;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), q.number);
  if (ec != std::errc{} || !std::isfinite(q.number)) return std::nullopt;
  std::string_view rest(end, static_cast<std::size_t>(text.data() + text.size() - end));
  const auto a = rest.find_first_not_of(" \t"), b = rest.find_last_not_of(" \t");
  if (a == std::string_view::npos) return std::nullopt;  // a bare number is not written with a unit
  q.unit = std::string(rest.substr(a, b - a + 1));
  return q;
}

std::string accepted_units(std::string_view unit) {
  std::string out;
  for (const UnitFactor& u : units_for(unit)) out += (out.empty() ? "" : ", ") + std::string(u.name);
  return out;
}

ConfigWarnings::ConfigWarnings() : outer_(g_innermost) { g_innermost = this; }

ConfigWarnings::~ConfigWarnings() { g_innermost = outer_; }

ConfigWarnings::PeriodScope::PeriodScope(double period_s) : outer_(g_period) { g_period = period_s; }

ConfigWarnings::PeriodScope::~PeriodScope() { g_period = outer_; }

double ConfigWarnings::period() { return g_period; }

void ConfigWarnings::add(std::string warning) {
  if (!g_innermost) return;
  auto& w = g_innermost->warnings_;
  for (const auto& x : w)
    if (x == warning) return;
  w.push_back(std::move(warning));
}

}  // namespace poltrack
